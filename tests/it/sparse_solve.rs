//! The sparse shift-invert solver against the dense one: the lowest
//! frequencies agree to 1e-9 relative, shapes span the same space (MAC),
//! repeated frequencies of a symmetric lattice all come out, bands count
//! every mode (Sturm), rigid-body modes of a floating model are exact.

use modescope::model::synthetic::{lattice, plate_row, with_soft_sensor};
use modescope::model::{Floor, Model, RigidKind, StiffnessForm};
use modescope::solve::{solve, solve_selected, ModeSet, Selection, SolverChoice};

fn sparse(model: &Model, sel: Selection) -> ModeSet {
    solve_selected(model, sel, SolverChoice::Sparse).unwrap()
}

/// The sparse mode `s` is the dense mode `d`: the same rigid flag and its
/// frequency to 1e-9 relative (a rigid mode's to 1e-6 of `fmax`, the
/// dense solve's highest, Hz: the dense solve leaves rigid modes at
/// rounding, not at 0).
fn assert_same_mode(d: &modescope::solve::Mode, s: &modescope::solve::Mode, fmax: f64) {
    assert_eq!(d.rigid_body, s.rigid_body, "mode {}", d.index);
    let scale = if d.rigid_body { fmax } else { d.frequency_hz };
    let rel = (d.frequency_hz - s.frequency_hz).abs() / scale;
    assert!(
        rel < 1e-9 || (d.rigid_body && rel < 1e-6),
        "mode {}: dense {} sparse {} rel {rel:e}",
        d.index,
        d.frequency_hz,
        s.frequency_hz
    );
}

/// The lowest `n` modes by the sparse solver are the dense solve's (their
/// frequencies, residuals and shapes); both sets are returned.
fn assert_same_lowest(model: &Model, n: usize) -> (ModeSet, ModeSet) {
    let dense = solve(model).unwrap();
    let sp = sparse(model, Selection::Lowest(n));
    assert_eq!(sp.modes.len(), n);
    assert_eq!(sp.solver.method, "sparse");
    assert!(!sp.solver.complete);
    assert!(sp.solver.sturm_checked_below.is_some());
    let fmax = dense.modes.last().unwrap().frequency_hz;
    for (d, s) in dense.modes.iter().zip(&sp.modes) {
        assert_same_mode(d, s, fmax);
        let res = s.residual.unwrap();
        assert!(res <= 1e-10, "mode {} residual {res:e}", s.index);
    }
    // The sparse shapes span the dense ones: each dense elastic shape
    // lies in the span of sparse shapes of (nearly) its frequency.
    for d in dense.modes.iter().take(n).filter(|m| !m.rigid_body) {
        let near: Vec<&modescope::solve::Mode> = sp
            .modes
            .iter()
            .filter(|s| (s.frequency_hz - d.frequency_hz).abs() <= 1e-6 * d.frequency_hz)
            .collect();
        let captured: f64 = near
            .iter()
            .map(|s| modescope::solve::shape_mac(model, &d.shape, &s.shape))
            .sum();
        assert!(
            captured > 1.0 - 1e-8,
            "mode {} captured {captured}",
            d.index
        );
    }
    (dense, sp)
}

#[test]
fn lowest_modes_of_a_row_match_the_dense_solve() {
    assert_same_lowest(&plate_row(60), 20);
}

#[test]
fn repeated_frequencies_of_a_symmetric_lattice_all_come_out() {
    let model = lattice(7, 7, false);
    let dense = solve(&model).unwrap();
    let repeated = dense
        .modes
        .windows(2)
        .take(20)
        .any(|w| (w[0].frequency_hz - w[1].frequency_hz).abs() < 1e-9 * w[1].frequency_hz);
    assert!(
        repeated,
        "the square lattice should have repeated frequencies"
    );
    assert_same_lowest(&model, 20);
}

#[test]
fn floating_lattice_has_six_exact_rigid_modes() {
    let model = lattice(6, 5, true).with_floor(Floor::Free);
    let sp = sparse(&model, Selection::Lowest(16));
    let rigid: Vec<_> = sp.modes.iter().filter(|m| m.rigid_body).collect();
    assert_eq!(rigid.len(), 6);
    assert!(rigid.iter().all(|m| m.frequency_hz == 0.0));
    assert_same_lowest(&model, 16);
}

#[test]
fn rigid_connections_are_eliminated_exactly() {
    let mut model = plate_row(70);
    // A weld, a ball joint and a plate welded to the ground.
    model.connections[3].stiffness = StiffnessForm::Rigid(RigidKind::All);
    model.connections[11].stiffness = StiffnessForm::Rigid(RigidKind::Translation);
    model.connections[20].stiffness = StiffnessForm::Rigid(RigidKind::Translation);
    model.connections[40].stiffness = StiffnessForm::Rigid(RigidKind::All);
    assert_same_lowest(&model, 20);
}

/// The report names the coordinates the sparse solver worked on and how
/// many the exact constraints held: of 70 plates' 420, three ball joints
/// and two welds hold 3·3 + 2·6, and the modes total the rest.
#[test]
fn the_sparse_report_counts_the_coordinates_the_constraints_hold() {
    let mut model = plate_row(70);
    for (i, kind) in [
        (3, RigidKind::All),
        (11, RigidKind::Translation),
        (20, RigidKind::Translation),
        (30, RigidKind::Translation),
        (40, RigidKind::All),
    ] {
        model.connections[i].stiffness = StiffnessForm::Rigid(kind);
    }
    let set = sparse(&model, Selection::Lowest(5));
    let held = model.dof_count() - set.solver.total_modes;
    assert_eq!(held, 3 * 3 + 2 * 6);
    let solve = solve(&model).unwrap();
    assert_eq!(set.solver.total_modes, solve.modes.len());
    assert!(
        set.solver.reason.starts_with(&format!(
            "{} coordinates ({} less {held} held by rigid connections)",
            set.solver.total_modes,
            model.dof_count()
        )),
        "{}",
        set.solver.reason
    );
    let free = sparse(&plate_row(70), Selection::Lowest(5));
    assert!(
        free.solver.reason.starts_with("420 coordinates:"),
        "{}",
        free.solver.reason
    );
}

#[test]
fn rigid_connections_that_close_loops_are_eliminated_exactly() {
    let mut model = lattice(6, 5, true);
    let mut set = |name: &str, kind: RigidKind| {
        let c = model
            .connections
            .iter_mut()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("{name}"));
        c.stiffness = StiffnessForm::Rigid(kind);
    };
    // A welded square frame, a ring of ball joints, and a loop through the
    // ground (two tiles welded to it and to each other).
    for name in ["linkx1_1", "linkx1_2", "linky0_2", "linky1_2"] {
        set(name, RigidKind::All);
    }
    for name in ["linkx4_2", "linkx4_3", "linky3_3", "linky4_3"] {
        set(name, RigidKind::Translation);
    }
    for name in ["leg5_0_0", "leg5_1_0", "linky5_1"] {
        set(name, RigidKind::All);
    }
    let dense = solve(&model).unwrap();
    let sp = sparse(&model, Selection::Lowest(20));
    // The loops' redundant equations are dropped, no more: as many
    // coordinates are left as the dense null space keeps.
    assert_eq!(sp.solver.total_modes, dense.modes.len());
    assert_same_lowest(&model, 20);
}

#[test]
fn a_large_model_welded_into_one_body_is_solved_on_its_six_coordinates() {
    // 120 plates (720 coordinates) welded into one rigid body on its legs:
    // the automatic choice solves the six coordinates left densely.
    let mut model = plate_row(120);
    for c in model.connections.iter_mut().filter(|c| c.body_b.is_some()) {
        c.stiffness = StiffnessForm::Rigid(RigidKind::All);
    }
    assert!(model.dof_count() > modescope::solve::partial::DENSE_MAX_DOF);
    let set = solve_selected(&model, Selection::Lowest(4), SolverChoice::Auto).unwrap();
    assert_eq!(set.solver.method, "dense");
    assert_eq!(set.solver.total_modes, 6);
    assert!(!set.solver.complete);
    let dense = solve(&model).unwrap();
    assert_eq!(dense.modes.len(), 6);
    assert_eq!(set.modes.len(), 4);
    for (d, s) in dense.modes.iter().zip(&set.modes) {
        assert!((d.frequency_hz / s.frequency_hz - 1.0).abs() < 1e-9);
        assert!(modescope::solve::shape_mac(&model, &d.shape, &s.shape) > 1.0 - 1e-9);
    }
}

#[test]
fn a_band_holds_every_mode_in_it() {
    let model = lattice(8, 6, true);
    let dense = solve(&model).unwrap();
    let (fmin, fmax) = (
        dense.modes[9].frequency_hz * 0.999,
        dense.modes[33].frequency_hz * 1.001,
    );
    let want: Vec<f64> = dense
        .modes
        .iter()
        .filter(|m| m.frequency_hz >= fmin && m.frequency_hz <= fmax)
        .map(|m| m.frequency_hz)
        .collect();
    let sp = sparse(
        &model,
        Selection::Band {
            fmin_hz: fmin,
            fmax_hz: fmax,
        },
    );
    assert_eq!(sp.modes.len(), want.len());
    assert_eq!(sp.modes[0].index, 10);
    for (w, s) in want.iter().zip(&sp.modes) {
        assert!((w - s.frequency_hz).abs() < 1e-9 * w);
    }
}

#[test]
fn a_band_from_zero_holds_every_mechanism_of_a_free_model() {
    // The optical table set free: six rigid motions of the whole and nine
    // mechanisms (stage freedoms no connection holds once the floor is
    // gone), all at 0 Hz to rounding, some a hair below zero.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/optical_table.json");
    let mut model = modescope::model::load(&path).unwrap().model;
    model.floor = Floor::Free;
    let band = Selection::Band {
        fmin_hz: 0.0,
        fmax_hz: 200.0,
    };
    let dense = solve_selected(&model, band, SolverChoice::Dense).unwrap();
    let sp = sparse(&model, band);
    let zero = |set: &ModeSet| set.modes.iter().filter(|m| m.frequency_hz < 1e-3).count();
    assert_eq!(zero(&dense), 15);
    assert_eq!(zero(&sp), 15);
    assert_eq!(sp.modes.len(), dense.modes.len());
    let indices: Vec<usize> = sp.modes.iter().map(|m| m.index).collect();
    assert_eq!(indices, (1..=dense.modes.len()).collect::<Vec<_>>());
    for (d, s) in dense.modes.iter().zip(&sp.modes).skip(15) {
        assert!((d.frequency_hz / s.frequency_hz - 1.0).abs() < 1e-9);
    }
}

#[test]
fn automatic_choice_is_dense_for_small_models_and_reported() {
    let small = plate_row(4);
    let set = solve_selected(&small, Selection::Lowest(5), SolverChoice::Auto).unwrap();
    assert_eq!(set.solver.method, "dense");
    assert_eq!(set.modes.len(), 5);
    assert!(!set.solver.complete);
    let large = plate_row(120);
    let set = solve_selected(&large, Selection::Lowest(5), SolverChoice::Auto).unwrap();
    assert_eq!(set.solver.method, "sparse");
    // Most of a mid-sized model's modes: the dense solver, said so.
    let set = solve_selected(&large, Selection::Lowest(200), SolverChoice::Auto).unwrap();
    assert_eq!(set.solver.method, "dense");
    assert!(
        set.solver.reason.contains("200 of 720 modes asked"),
        "{}",
        set.solver.reason
    );
    assert_eq!(set.modes.len(), 200);
    // A band is counted first (a Sturm count), then handed over the same way.
    let dense = solve(&large).unwrap();
    let band = Selection::Band {
        fmin_hz: 0.0,
        fmax_hz: dense.modes[150].frequency_hz * 1.0001,
    };
    let set = solve_selected(&large, band, SolverChoice::Auto).unwrap();
    assert_eq!(set.solver.method, "dense");
    assert_eq!(set.modes.len(), 151);
}

/// A band of hundreds of modes is solved slice by slice (each slice
/// bounded by Sturm counts); every mode comes out, numbered as the dense
/// solve numbers it, from 0 Hz and from inside the spectrum, on a lattice
/// with repeated frequencies (no cut may fall inside a pair) and with a
/// soft local mode far below the rest as well.
#[test]
fn a_wide_band_is_solved_in_slices_and_misses_no_mode() {
    for model in [
        lattice(8, 6, true),
        lattice(8, 6, false),
        with_soft_sensor(lattice(8, 6, true)),
    ] {
        let dense = solve(&model).unwrap();
        let n = dense.modes.len();
        let f = |i: usize| dense.modes[i].frequency_hz;
        for band in [
            (0.0, f(3 * n / 4) * 1.0001),
            (f(8) * 0.9999, f(n - 9) * 1.0001),
        ] {
            // More than the 160 above which a band is sliced.
            assert_band_as_dense(&model, &dense, band, 160);
        }
    }
}

/// A free-floating model's wide band, in slices above its rigid-body
/// modes (deflated from each slice): from 0 Hz it holds the six rigid
/// modes at 0 Hz and then every elastic one; from above them, every mode
/// with the index it has in the whole spectrum.
#[test]
fn a_wide_band_of_a_floating_model_is_solved_in_slices_and_misses_no_mode() {
    let mut model = lattice(12, 8, true);
    model.floor = Floor::Free;
    let dense = solve(&model).unwrap();
    let n = dense.modes.len();
    let f = |i: usize| dense.modes[i].frequency_hz;
    for band in [
        (0.0, f(n - 9) * 1.0001),
        (f(10) * 0.9999, f(n - 9) * 1.0001),
    ] {
        // More than the 500 above which a floating model's band is sliced.
        assert_band_as_dense(&model, &dense, band, 500);
    }
}

/// The sparse band `fmin..fmax` (Hz) holds the dense solve's modes in it
/// (and its rigid-body modes when it starts at 0 Hz), more than
/// `more_than` of them, with the same indices, rigid flags and
/// frequencies.
fn assert_band_as_dense(
    model: &Model,
    dense: &ModeSet,
    (fmin, fmax): (f64, f64),
    more_than: usize,
) {
    let fmax_all = dense.modes.last().unwrap().frequency_hz;
    let want: Vec<_> = dense
        .modes
        .iter()
        .filter(|m| {
            (m.rigid_body && fmin == 0.0) || (m.frequency_hz >= fmin && m.frequency_hz <= fmax)
        })
        .collect();
    assert!(want.len() > more_than, "{}", want.len());
    let sp = sparse(
        model,
        Selection::Band {
            fmin_hz: fmin,
            fmax_hz: fmax,
        },
    );
    assert_eq!(sp.modes.len(), want.len(), "{fmin}..{fmax} Hz");
    for (w, s) in want.iter().zip(&sp.modes) {
        assert_eq!(w.index, s.index);
        assert_same_mode(w, s, fmax_all);
    }
}

/// The reduced K and M are symmetric bit for bit (only their lower
/// triangle is ever summed), with ties eliminated as well, and equal the
/// dense assembly's K where no coordinate is tied.
#[test]
fn sparse_matrices_are_exactly_symmetric_and_match_the_dense_assembly() {
    use modescope::solve::assembly::assemble;
    use modescope::solve::sparse_assembly::assemble_sparse;
    let mut tied = lattice(4, 3, true);
    tied.connections[0].stiffness = StiffnessForm::Rigid(RigidKind::All);
    for model in [lattice(4, 3, true), tied] {
        let sys = assemble_sparse(&model).unwrap();
        for a in [&sys.stiffness, &sys.mass] {
            let dense = a.to_dense();
            for i in 0..dense.nrows() {
                for j in 0..i {
                    assert_eq!(dense[(i, j)].to_bits(), dense[(j, i)].to_bits());
                }
            }
        }
    }
    // The second has enough connections (2 475) to be formed on every core.
    for model in [lattice(4, 3, true), lattice(25, 20, true)] {
        let sys = assemble_sparse(&model).unwrap();
        let dense = assemble(&model).unwrap();
        let sparse_k = sys.stiffness.to_dense();
        let scale = (0..sparse_k.nrows())
            .map(|i| sparse_k[(i, i)].abs())
            .fold(0.0, f64::max);
        for i in 0..sparse_k.nrows() {
            for j in 0..sparse_k.ncols() {
                let d = (sparse_k[(i, j)] - dense.stiffness[(i, j)]).abs();
                assert!(d <= 1e-12 * scale, "K[{i},{j}] differs by {d}");
            }
        }
        assert_eq!(sys.connections.len(), dense.connections.len());
        for (s, d) in sys.connections.iter().zip(&dense.connections) {
            assert_eq!((s.index, s.stiffness.k), (d.index, d.stiffness.k));
        }
    }
}

/// A lattice with a light sensor on a soft mount on one tile: its lowest
/// mode is local, far below the rigid motions of the whole on the legs.
fn lattice_with_a_sensor() -> Model {
    with_soft_sensor(lattice(6, 5, true))
}

#[test]
fn a_local_mode_far_below_the_assembly_is_found_with_the_rest() {
    let model = lattice_with_a_sensor();
    let dense = solve(&model).unwrap();
    // 5 Hz against the lattice's 37 Hz: the shift guessed from the whole
    // model's rigid motions lies above it, and the solve must not lose it.
    assert!(dense.modes[0].frequency_hz < 0.2 * dense.modes[6].frequency_hz);
    assert_same_lowest(&model, 20);
}

/// A soft free plate: its elastic modes lie below 10⁻⁷ of its highest
/// eigenvalue, nearer zero than `−10⁻⁶ max Kᵢᵢ/Mᵢᵢ` lies below it; the far
/// shift is taken near zero instead, and the lowest modes (six rigid, then
/// the elastic ones) agree with the dense solve.
#[test]
fn a_soft_free_plate_gets_its_lowest_elastic_modes_as_the_dense_solve_does() {
    let mut model = lattice(12, 10, true).with_floor(Floor::Free);
    soften_turning(&mut model);
    assert_below_of_highest(&model, 6, 1e-7);
    assert_same_lowest(&model, 18);
}

/// Every six-entry diagonal connection a hundred times softer in its
/// rotations.
fn soften_turning(model: &mut Model) {
    for c in model.connections.iter_mut() {
        if let StiffnessForm::Diagonal { k, .. } = &mut c.stiffness {
            if k.len() == 6 {
                k[3..].iter_mut().for_each(|x| *x *= 1e-2);
            }
        }
    }
}

/// The premise of a test: the dense solve's mode `index` (from 0) lies
/// below `fraction` of its highest eigenvalue.
fn assert_below_of_highest(model: &Model, index: usize, fraction: f64) {
    let dense = solve(model).unwrap();
    let highest = dense.modes.last().unwrap().eigenvalue;
    assert!(
        dense.modes[index].eigenvalue < fraction * highest,
        "the premise: {} against {highest}",
        dense.modes[index].eigenvalue
    );
}

/// A small segmented mirror whose segments' ties are a hundred times
/// softer than the primary's: its pistons, tips and tilts crowd into a
/// cluster a few tenths of a per cent wide.
fn mirror_of_soft_ties() -> Model {
    let mut model = modescope::model::synthetic::segmented_mirror(8.0, 1.0);
    for c in model.connections.iter_mut() {
        if let (true, StiffnessForm::Diagonal { k, .. }) =
            (c.name.starts_with("tie"), &mut c.stiffness)
        {
            k.iter_mut().for_each(|x| *x *= 0.01);
        }
    }
    model
}

/// A segmented mirror's segments, alike and coupled only through their
/// subcells' ties, put their pistons, tips and tilts in a cluster a few
/// tenths of a per cent wide. Seen from under the rigid motions' guess the
/// cluster does not come apart (the first slice found none of it), so a
/// sliced band from 0 Hz moves its first edge to just below the cluster's
/// lowest member; every mode of the band comes out, as the dense solve
/// has them.
#[test]
fn a_band_from_zero_over_a_tight_cluster_of_alike_segments_misses_no_mode() {
    let model = mirror_of_soft_ties();
    let dense = solve(&model).unwrap();
    let top = dense.modes[179].frequency_hz;
    let lowest = dense.modes[0].frequency_hz;
    assert!(top / lowest < 1.01, "a cluster: {lowest} .. {top} Hz");
    let band = Selection::Band {
        fmin_hz: 0.0,
        fmax_hz: top * (1.0 + 1e-7),
    };
    let sp = sparse(&model, band);
    assert_eq!(sp.modes.len(), 180);
    for (d, s) in dense.modes.iter().zip(&sp.modes) {
        assert_eq!(d.index, s.index);
        assert!((d.frequency_hz / s.frequency_hz - 1.0).abs() < 1e-9);
    }
}

/// More lowest modes than one space is asked for come slice by slice, as a
/// band of as many would: over the same cluster and past it, every one
/// as the dense solve has it (frequency, residual, shape), numbered alike,
/// and the Sturm count's point lies just above the last.
#[test]
fn many_lowest_modes_over_a_tight_cluster_come_in_slices_and_miss_none() {
    let model = mirror_of_soft_ties();
    // Not 190: the 190th and 191st are one of the symmetry's pairs, and
    // the set would hold either combination of the two.
    let wanted = 191;
    let (dense, sp) = assert_same_lowest(&model, wanted);
    assert!(sp.solver.reason.contains("slices"), "{}", sp.solver.reason);
    for (d, s) in dense.modes.iter().zip(&sp.modes) {
        assert_eq!(d.index, s.index);
    }
    // Just above the last mode asked: only copies of it (the mirror's
    // symmetry pairs modes) may lie between.
    let checked = sp.solver.sturm_checked_below.expect("certified");
    let last = dense.modes[wanted - 1].eigenvalue;
    for m in dense.modes.iter().filter(|m| m.eigenvalue < checked) {
        assert!(
            m.index <= wanted || (m.eigenvalue / last - 1.0).abs() < 1e-9,
            "mode {} at {} rad²/s² lies below the checked {checked}",
            m.index,
            m.eigenvalue
        );
    }
    assert!(
        checked > last && checked < last * (1.0 + 1e-6),
        "{checked} {last}"
    );
}

/// A band above modes it leaves out is solved from its lower edge, not by
/// one space from the lowest mode up: the modes of the band, numbered by
/// the count below it, as the dense solve has them.
#[test]
fn a_band_above_modes_it_leaves_out_starts_at_its_lower_edge() {
    let model = mirror_of_soft_ties();
    let dense = solve(&model).unwrap();
    // Between two modes from the `a`-th on that stand apart (the mirror's
    // symmetry pairs many).
    let between = |a: usize| {
        let f = |i: usize| dense.modes[i].frequency_hz;
        let i = (a..).find(|&i| f(i) / f(i - 1) - 1.0 > 1e-6).unwrap();
        (i, 0.5 * (f(i - 1) + f(i)))
    };
    let ((lo, fmin_hz), (hi, fmax_hz)) = (between(300), between(330));
    let sp = sparse(&model, Selection::Band { fmin_hz, fmax_hz });
    assert!(sp.solver.reason.contains("slice"), "{}", sp.solver.reason);
    let inside: Vec<_> = dense
        .modes
        .iter()
        .filter(|m| m.frequency_hz >= fmin_hz && m.frequency_hz <= fmax_hz)
        .collect();
    assert_eq!(inside.len(), hi - lo);
    assert_eq!(sp.modes.len(), inside.len());
    for (d, s) in inside.iter().zip(&sp.modes) {
        assert_eq!(d.index, s.index);
        assert!((d.frequency_hz / s.frequency_hz - 1.0).abs() < 1e-9);
    }
}

/// The tile lattice standing on legs along its rim only, its links a
/// hundred times softer in rotation: a plate held at its edge, whose
/// lowest modes (its drum modes) lie orders of magnitude below its
/// stiffest coordinate's `K/M`. For 14 × 12 tiles the 20th lies at
/// `6.4·10⁻⁶` of the highest eigenvalue, within a few times the distance
/// of the old grounded far shift (`−10⁻⁶ max Kᵢᵢ/Mᵢᵢ`) from zero.
fn held_at_its_edge(nx: usize, ny: usize) -> Model {
    let mut model = lattice(nx, ny, true);
    let on_rim = |b: usize| {
        let (ix, iy) = (b % nx, b / nx);
        ix == 0 || iy == 0 || ix == nx - 1 || iy == ny - 1
    };
    model
        .connections
        .retain(|c| !c.is_grounded() || c.body_a.or(c.body_b).is_some_and(on_rim));
    soften_turning(&mut model);
    model
}

#[test]
fn a_plate_held_at_its_edge_gets_its_lowest_modes_as_the_dense_solve_does() {
    let model = held_at_its_edge(14, 12);
    assert_below_of_highest(&model, 19, 1e-5);
    assert_same_lowest(&model, 20);
}

#[test]
fn a_held_plate_with_a_tile_free_to_turn_gets_its_mechanisms_and_its_drum_modes() {
    // One tile hung on a single spring of three translations at its
    // centre of mass, nothing else: it turns freely, three mechanisms at
    // 0 Hz in a model that is otherwise held.
    let mut model = held_at_its_edge(14, 12);
    let loose = model.bodies.len() / 2;
    model
        .connections
        .retain(|c| c.body_a != Some(loose) && c.body_b != Some(loose));
    model.connections.push(modescope::model::Connection {
        name: "hanger".into(),
        body_a: Some(loose),
        body_b: None,
        point: model.bodies[loose].com,
        role: None,
        stiffness: StiffnessForm::Diagonal {
            k: vec![1e5; 3],
            axes: None,
        },
        loss_factor: None,
    });
    let (dense, sp) = assert_same_lowest(&model, 20);
    let zero = |set: &ModeSet| {
        set.modes
            .iter()
            .take(20)
            .filter(|m| m.frequency_hz < 1e-3)
            .count()
    };
    assert_eq!(zero(&dense), 3);
    assert_eq!(zero(&sp), 3);
}
