//! `modescope open FILE.json`: the desktop app on a model file; bare
//! `modescope` opens it on the built-in example (`models/dmm.json`).

use std::path::PathBuf;

/// Arguments of `modescope open`.
#[derive(Debug, clap::Args)]
pub struct OpenArgs {
    /// The model file (`modescope-model/1` JSON); without it, the built-in
    /// example.
    pub file: Option<PathBuf>,
    /// Measured modal data to open beside the model (`modescope-measured/1`
    /// JSON or a UFF file with mode shapes).
    #[arg(long, value_name = "MEASURED")]
    pub measured: Option<PathBuf>,
}

/// Runs `modescope open`.
pub fn run(args: OpenArgs) -> anyhow::Result<()> {
    open_app_with(args.file, args.measured)
}

/// Opens the app on a model (or the built-in example) with measured data
/// beside it when `measured` is given.
#[cfg(feature = "gui")]
pub fn open_app_with(path: Option<PathBuf>, measured: Option<PathBuf>) -> anyhow::Result<()> {
    use crate::ui::AppState;
    use anyhow::Context;
    crate::ui::run_window(move |waker| {
        let mut state = match path {
            Some(p) => {
                let loaded =
                    crate::model::load(&p).with_context(|| format!("opening `{}`", p.display()))?;
                AppState::new(loaded, Some(p), Some(waker))
            }
            None => AppState::example(Some(waker)).context("the built-in example")?,
        };
        if let Some(m) = measured {
            // The measured data are placed on the solved model.
            state.wait_for_solution(std::time::Duration::from_secs(60));
            if !state.open_measured(&m) {
                anyhow::bail!("{}", state.status);
            }
        }
        Ok(state)
    })
}

/// Without the `gui` feature there is no app.
#[cfg(not(feature = "gui"))]
pub fn open_app_with(path: Option<PathBuf>, measured: Option<PathBuf>) -> anyhow::Result<()> {
    let _ = measured;
    open_app(path)
}

/// Opens the app window on a model file, or on the built-in example when
/// `path` is `None`; returns when the window closes.
#[cfg(feature = "gui")]
pub fn open_app(path: Option<PathBuf>) -> anyhow::Result<()> {
    open_app_with(path, None)
}

/// Without the `gui` feature there is no app.
#[cfg(not(feature = "gui"))]
pub fn open_app(path: Option<PathBuf>) -> anyhow::Result<()> {
    let _ = path;
    Err(anyhow::anyhow!(
        "this build has no app (built without the `gui` feature); use a subcommand (see --help)"
    ))
}
