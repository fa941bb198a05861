//! Renders the whole app offscreen (egui_kittest on wgpu, lavapipe on a
//! machine without a GPU) at each step of the test workflow, for docs and
//! design reviews: the example monochromator with its example shaker test
//! open, after Diagnose, and after Apply. Writes `target/app-*.png`, and the
//! view's own PNG export of the test mode over its paired model mode.
//!
//! `cargo run --features ui-tests --example app_snapshot`

use egui::accesskit::Role;
use egui_kittest::kittest::{by, Queryable};
use egui_kittest::wgpu::{create_render_state, default_wgpu_setup, WgpuTestRenderer};
use egui_kittest::Harness;
use modescope::render::{Renderer, TargetFormat};
use modescope::ui::viewport::ViewResources;
use modescope::ui::{App, AppState};

fn main() -> anyhow::Result<()> {
    let rs = create_render_state(
        default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let format = TargetFormat {
        color: rs.target_format,
        depth: None,
        sample_count: 1,
    };
    rs.renderer
        .write()
        .callback_resources
        .insert(ViewResources {
            renderer: Renderer::new(&rs.device, format),
        });
    let mut state = AppState::example(None)?;
    state.view.playing = false;
    state.view.phase = 0.0;
    state.view.amplitude = 0.12;
    let measured = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/dmm_test.uff");
    anyhow::ensure!(state.open_measured(&measured), "{}", state.status);
    if let Some(m) = &mut state.measurement {
        m.selected = 3;
    }
    let mut h = Harness::builder()
        .with_size(egui::vec2(1600.0, 1000.0))
        .renderer(WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut App| app.ui(ui), App::new(state));
    h.run();
    let save = |h: &mut Harness<'_, App>, name: &str| -> anyhow::Result<()> {
        let img = h.render().map_err(anyhow::Error::msg)?;
        let path = format!("target/app-{name}.png");
        img.save(&path)?;
        println!("wrote {path}");
        Ok(())
    };
    save(&mut h, "test-open")?;
    h.get(by().label("Diagnose").role(Role::Button))
        .click_accesskit();
    h.run();
    // Scroll the test panel to its end, where the result is.
    h.get(by().label("Apply").role(Role::Button)).scroll_to_me();
    h.run();
    save(&mut h, "diagnosed")?;
    // The view's own export (F12) of the test mode over its model mode.
    h.state_mut().state.export.folder = "target".into();
    h.key_press(egui::Key::F12);
    h.run();
    h.state_mut()
        .finish_exports(std::time::Duration::from_secs(120));
    println!("{}", h.state().state.status);
    h.get(by().label("Apply").role(Role::Button))
        .click_accesskit();
    h.run();
    save(&mut h, "applied")?;
    Ok(())
}
