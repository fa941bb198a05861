//! `modescope open FILE.json`: the desktop app on a model file; bare
//! `modescope` opens it on the built-in example (`models/dmm.json`).

use std::path::PathBuf;

/// Arguments of `modescope open`.
#[derive(Debug, clap::Args)]
pub struct OpenArgs {
    /// The model file (`modescope-model/1` JSON); without it, the built-in
    /// example.
    pub file: Option<PathBuf>,
}

/// Runs `modescope open`.
pub fn run(args: OpenArgs) -> anyhow::Result<()> {
    open_app(args.file)
}

/// Opens the app window on a model file, or on the built-in example when
/// `path` is `None`; returns when the window closes.
#[cfg(feature = "gui")]
pub fn open_app(path: Option<PathBuf>) -> anyhow::Result<()> {
    use crate::ui::AppState;
    use anyhow::Context;
    crate::ui::run_window(move |waker| match path {
        Some(p) => {
            let loaded =
                crate::model::load(&p).with_context(|| format!("opening `{}`", p.display()))?;
            Ok(AppState::new(loaded, Some(p), Some(waker)))
        }
        None => AppState::example(Some(waker)).context("the built-in example"),
    })
}

/// Without the `gui` feature there is no app.
#[cfg(not(feature = "gui"))]
pub fn open_app(path: Option<PathBuf>) -> anyhow::Result<()> {
    let _ = path;
    Err(anyhow::anyhow!(
        "this build has no app (built without the `gui` feature); use a subcommand (see --help)"
    ))
}
