//! The integration tests, one binary so that CI links once: each module is
//! what used to be its own test file. The GPU-dependent modules are compiled
//! only with the features they need (`render_golden`: `gui`;
//! `ui_kittest`: `ui-tests`).
// Helper functions of tests (outside `#[test]`) fail loudly on broken
// assumptions too: that is what a test is for.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../common/mod.rs"]
mod common;

mod bad_input;
mod cli_small;
mod correlate_cli;
mod diagnose_families;
mod diagnose_hidden;
mod examples;
mod fuzz;
mod harwell_boeing;
mod large_models;
mod model_forms;
mod physics;
mod properties;
mod real_data;
#[cfg(feature = "gui")]
mod render_golden;
mod respond_cli;
mod save_kill;
mod sparse_solve;
mod studies;
mod uff_model;
mod uff_samples;
#[cfg(feature = "ui-tests")]
mod ui_kittest;
mod vocabulary;
mod worker;
