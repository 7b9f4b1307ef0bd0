//! Modal analysis and frequency response functions of the averaged model (docs/model.md §5) against
//! oracles: the simulator's natural frequencies, uncoupled single bodies, a 2-DoF chain in closed
//! form, resonance peaks, eigenvector residuals, reciprocity and the static compliance of the
//! spring network.

use std::f64::consts::TAU;

use hdvib::dof::Axis;
use hdvib::modal::{AveragedSystem, DofInfo, LinearModel, Mode, ModeKind, Whirl};
use hdvib::parameters::{MeshSource, RollerSource, StiffnessSeries};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Config, Dof, Model, Preset, Quantity};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

fn linear(config: &Config) -> LinearModel {
    Model::new(config).unwrap().linear_model().unwrap()
}

fn exp1() -> LinearModel {
    linear(&Preset::Exp1.config())
}

fn complex(m: &DMatrix<f64>) -> DMatrix<C64> {
    m.map(|v| C64::new(v, 0.0))
}

/// `‖(λ²I + λC̄ + Ā)φ‖ / (‖Ā‖ ‖φ‖)`, computed here from the model's matrices.
fn relative_residual(model: &LinearModel, lambda: C64, phi: &[C64]) -> f64 {
    let phi = DVector::from_column_slice(phi);
    let a = complex(model.stiffness_over_mass());
    let c = complex(model.damping_over_mass());
    let r = &a * &phi + &c * &phi * lambda + &phi * (lambda * lambda);
    r.norm() / (model.stiffness_over_mass().norm() * phi.norm())
}

/// The exp1 natural frequencies the simulator reports (Hz, rounded).
const EXP1_HZ: [f64; 9] = [
    1527.0, 6112.0, 6112.0, 6619.0, 6619.0, 8016.0, 8016.0, 21648.0, 30820.0,
];

#[test]
fn exp1_natural_frequencies_are_the_simulators() {
    let config = Preset::Exp1.config();
    let built = Model::new(&config).unwrap();
    let model = built.linear_model().unwrap();
    let modes = model.modes();
    assert_eq!(modes.len(), 9);
    assert!(modes.iter().all(|m| m.oscillatory));

    // What `simulate` reports (from AveragedSystem::natural_angular_frequencies).
    let short = SimOptions::default().with_duration(0.001).with_settle(0.0);
    let reported = built
        .simulate(&short, &[], &mut no_progress)
        .unwrap()
        .stats
        .natural_frequencies_hz;
    assert_eq!(reported.len(), 9);
    let undamped = model.undamped_natural_frequencies_hz();
    for (u, r) in undamped.iter().zip(&reported) {
        assert!((u / r - 1.0).abs() < 1e-12, "{u} vs {r}");
    }
    // And AveragedSystem of the two subsystems, computed here.
    let drive = built.drive();
    let period = config.kinematics().response_period;
    let mut direct: Vec<f64> =
        AveragedSystem::of(&hdvib::dynamics::Translational(drive), period, 6000)
            .natural_angular_frequencies()
            .unwrap()
            .into_iter()
            .chain(
                AveragedSystem::of(&hdvib::dynamics::Torsional(drive), period, 6000)
                    .natural_angular_frequencies()
                    .unwrap(),
            )
            .map(|w| w / TAU)
            .collect();
    direct.sort_by(f64::total_cmp);

    // Without damping the quadratic eigenproblem is λ² = −eig(Ā): |λ| = sqrt(|eig Ā|) exactly.
    let undamped_model = LinearModel::new(
        model.masses().to_vec(),
        model.stiffness_over_mass().clone(),
        DMatrix::zeros(9, 9),
        model.dofs().to_vec(),
    )
    .unwrap();
    for ((m, r), d) in undamped_model.modes().iter().zip(&reported).zip(&direct) {
        assert!(
            (m.natural_hz / r - 1.0).abs() < 1e-9,
            "{} vs {r}",
            m.natural_hz
        );
        assert!(
            (m.natural_hz / d - 1.0).abs() < 1e-9,
            "{} vs {d}",
            m.natural_hz
        );
        // The circulatory ±ωn cfc alone moves the x-y pairs off the imaginary axis by
        // ±ε/(2|λ|²), ε ≈ 75 1/s²: a damping ratio of ±1.5e-8 (without damping it flutters).
        assert!(m.damping_ratio.abs() < 1e-7, "{}", m.damping_ratio);
    }
    // With damping, |λ| moves by the second-order effect of the non-proportional damping
    // (the roller dampings between cam and flexspline): 4.6e-6 for the 6619 and 8016 Hz pairs,
    // below 1e-10 for the others.
    for (m, r) in modes.iter().zip(&reported) {
        assert!(
            (m.natural_hz / r - 1.0).abs() < 1e-5,
            "{} vs {r}",
            m.natural_hz
        );
    }
    for (m, f) in modes.iter().zip(EXP1_HZ) {
        assert!((m.natural_hz - f).abs() < 0.5, "{} vs {f}", m.natural_hz);
    }
    let kinds: Vec<ModeKind> = modes.iter().map(|m| m.kind).collect();
    use ModeKind::{Torsional as R, Translational as T};
    assert_eq!(kinds, [R, T, T, T, T, T, T, R, R]);
    assert_eq!(modes[0].dominant, "tw");
    assert_eq!(modes[0].description, "cam, torsion");
    assert_eq!(modes[7].dominant, "tf");
    assert_eq!(modes[8].dominant, "tc");
    assert_eq!(model.natural_frequencies_hz().len(), 9);
}

#[test]
fn exp1_translational_pairs_are_forward_and_backward_whirls() {
    // The circulatory ±ωn cfc of the averaged mesh damping splits each x-y pair into circular
    // modes: half the energy in x, half in y, one whirling with the input, one against.
    let modes = exp1().modes();
    for (pair, body) in [(1, "circular spline"), (3, "cam"), (5, "flexspline")] {
        let (a, b) = (&modes[pair], &modes[pair + 1]);
        let mut senses = [a.whirl, b.whirl];
        senses.sort_by_key(|w| format!("{w:?}"));
        assert_eq!(senses, [Some(Whirl::Backward), Some(Whirl::Forward)]);
        for m in [a, b] {
            assert!(
                m.description.starts_with(&format!("{body}, x-y whirl")),
                "{}",
                m.description
            );
            assert!(m.dominant.starts_with('y'), "{}", m.dominant);
            let (x, y) = (m.dominant_index - 1, m.dominant_index);
            assert!((m.energy_share[x] - m.energy_share[y]).abs() < 1e-6);
            // Circular: |φx| = |φy| and a quarter period apart.
            assert!((m.shape[x].norm() - 1.0).abs() < 1e-3);
            assert!(m.shape[x].re.abs() < 1e-3);
        }
    }
}

/// `config` with every coupling between the bodies removed: mesh stiffness and damping 0, roller
/// stiffness series 0, roller damping 0. The config checks refuse zero stiffness means (a
/// zero-mean series is not a usable contact), so the model is built directly.
fn uncoupled(mut c: Config) -> Config {
    c.mesh.source = MeshSource::Given;
    c.mesh.stiffness = 0.0;
    c.mesh.damping = 0.0;
    c.rollers.source = RollerSource::Series;
    let zero = StiffnessSeries {
        mean: 0.0,
        even_orders: vec![],
        phases: vec![],
    };
    (c.rollers.x, c.rollers.y, c.rollers.tau) = (zero.clone(), zero.clone(), zero);
    c.rollers.damping = [0.0; 3];
    c
}

#[test]
fn uncoupled_bodies_are_single_oscillators() {
    let mut c = uncoupled(Preset::Exp1.config());
    assert!(
        c.validate_model().is_err() && Model::new(&c).is_err(),
        "zero couplings are refused by the checks"
    );
    // Make two supports overdamped to cover that branch too: ζ = c / (2 sqrt(k m)) > 1.
    c.cam.support_damping[2] = 20.0; // ζ = 1.56
    c.flexspline.support_damping[0] = 5e4; // ζ = 1.23
    let model = Model::unvalidated(&c).unwrap().linear_model().unwrap();
    let modes = model.modes();
    assert_eq!(modes.len(), 9);
    let mut seen: Vec<usize> = modes.iter().map(|m| m.dominant_index).collect();
    seen.sort();
    assert_eq!(seen, (0..9).collect::<Vec<_>>());
    let bodies = [&c.cam, &c.flexspline, &c.circular_spline];
    for m in &modes {
        let d = m.dominant_index;
        let (body, direction) = (bodies[d / 3], d % 3);
        let mass = if direction == 2 {
            body.inertia
        } else {
            body.mass
        };
        let k = body.support_stiffness[direction];
        let damping = body.support_damping[direction];
        let wn = (k / mass).sqrt();
        let zeta = damping / (2.0 * (k * mass).sqrt());
        assert!((m.natural_hz * TAU / wn - 1.0).abs() < 1e-9, "{m:?}");
        assert!((m.damping_ratio / zeta - 1.0).abs() < 1e-9, "{m:?}: {zeta}");
        assert_eq!(m.oscillatory, zeta < 1.0);
        assert!(m.energy_share[d] == 1.0, "{:?}", m.energy_share);
        assert!(m.residual < 1e-14, "{}", m.residual);
        if m.oscillatory {
            let damped = wn * (1.0 - zeta * zeta).sqrt() / TAU;
            assert!((m.damped_hz / damped - 1.0).abs() < 1e-9);
        } else {
            assert_eq!(m.eigenvalues.len(), 2);
            assert_eq!(m.damped_hz, 0.0);
        }
    }
}

fn chain_dofs() -> Vec<DofInfo> {
    vec![
        DofInfo::new("x1", "mass 1", Axis::X),
        DofInfo::new("x2", "mass 2", Axis::X),
    ]
}

#[test]
fn two_dof_chain_matches_its_closed_form() {
    // ground -k1- m1 -k2- m2, proportional damping C = αK + βM.
    let (m1, m2, k1, k2) = (2.0, 1.0, 3.0e4, 2.0e4);
    let (alpha, beta) = (1e-5, 0.5);
    let k = DMatrix::from_row_slice(2, 2, &[k1 + k2, -k2, -k2, k2]);
    let mass = DMatrix::from_row_slice(2, 2, &[m1, 0.0, 0.0, m2]);
    let c = &k * alpha + &mass * beta;
    let inv_m = DMatrix::from_row_slice(2, 2, &[1.0 / m1, 0.0, 0.0, 1.0 / m2]);
    let model = LinearModel::new(vec![m1, m2], &inv_m * &k, &inv_m * &c, chain_dofs()).unwrap();

    // det(K − ω²M) = m1 m2 ω⁴ − B ω² + k1 k2 = 0.
    let b = m1 * k2 + m2 * (k1 + k2);
    let root = (b * b - 4.0 * m1 * m2 * k1 * k2).sqrt();
    let omegas = [
        ((b - root) / (2.0 * m1 * m2)).sqrt(),
        ((b + root) / (2.0 * m1 * m2)).sqrt(),
    ];
    let modes = model.modes();
    assert_eq!(modes.len(), 2);
    for (mode, w) in modes.iter().zip(omegas) {
        let zeta = (alpha * w * w + beta) / (2.0 * w);
        let lambda = C64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        assert!((mode.natural_hz * TAU / w - 1.0).abs() < 1e-12);
        assert!((mode.damping_ratio / zeta - 1.0).abs() < 1e-10);
        assert!((mode.eigenvalues[0] - lambda).norm() < 1e-12 * lambda.norm());
        // Undamped shape: φ2/φ1 = (k1 + k2 − ω² m1) / k2, real.
        let ratio = mode.shape[1] / mode.shape[0];
        let expected = (k1 + k2 - w * w * m1) / k2;
        assert!((ratio - C64::new(expected, 0.0)).norm() < 1e-10 * expected.abs().max(1.0));
        assert!(mode.residual < 1e-15);
    }

    // Receptance: the analytic inverse of Z = K − ω²M + jωC.
    for hz in [
        0.0,
        5.0,
        19.0,
        modes[0].damped_hz,
        40.0,
        modes[1].damped_hz,
        200.0,
    ] {
        let w = TAU * hz;
        let z = |i: usize, j: usize| C64::new(k[(i, j)] - w * w * mass[(i, j)], w * c[(i, j)]);
        let det = z(0, 0) * z(1, 1) - z(0, 1) * z(1, 0);
        let h = [
            [z(1, 1) / det, -z(0, 1) / det],
            [-z(1, 0) / det, z(0, 0) / det],
        ];
        let got = model.receptance(hz);
        let scale = h[0][0].norm().max(h[1][1].norm());
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (got[(i, j)] - h[i][j]).norm() < 1e-12 * scale,
                    "{hz} Hz [{i},{j}]"
                );
            }
        }
        let [disp, vel, acc] = [
            Quantity::Displacement,
            Quantity::Velocity,
            Quantity::Acceleration,
        ]
        .map(|q| model.frf(0, 1, q, &[hz])[0]);
        assert!((disp - h[1][0]).norm() < 1e-12 * scale);
        assert!((vel - h[1][0] * C64::new(0.0, w)).norm() < 1e-12 * scale * w.max(1.0));
        assert!((acc + h[1][0] * (w * w)).norm() < 1e-12 * scale * (w * w).max(1.0));
    }
}

/// The local maxima of `values` (interior points not below their neighbours), as indices.
fn local_maxima(values: &[f64]) -> Vec<usize> {
    (1..values.len() - 1)
        .filter(|&i| values[i] >= values[i - 1] && values[i] >= values[i + 1])
        .collect()
}

#[test]
fn each_mode_gives_a_receptance_peak_within_its_half_power_band() {
    let model = exp1();
    for m in model.modes() {
        let d = m.dominant_index;
        let width = 2.0 * m.damping_ratio * m.natural_hz;
        let (lo, hi) = ((m.damped_hz - width).max(0.0), m.damped_hz + width);
        let hz: Vec<f64> = (0..=4000)
            .map(|k| lo + (hi - lo) * k as f64 / 4000.0)
            .collect();
        let h: Vec<f64> = model
            .frf(d, d, Quantity::Displacement, &hz)
            .iter()
            .map(|v| v.norm())
            .collect();
        let peaks = local_maxima(&h);
        assert!(
            !peaks.is_empty(),
            "no peak of {} near {} Hz",
            m.dominant,
            m.damped_hz
        );
        let best = peaks.iter().map(|&i| hz[i]).fold(f64::NAN, |best, f| {
            if best.is_nan() || (f - m.damped_hz).abs() < (best - m.damped_hz).abs() {
                f
            } else {
                best
            }
        });
        // A displacement receptance peaks at fn sqrt(1 − 2ζ²) (single oscillator): 150 Hz below
        // the damped frequency for the cam torsion (ζ = 0.41). Measured: within 4e-4 of the band
        // (the scan step is 5e-4 of it) for every mode.
        assert!(
            (best - m.damped_hz).abs() <= 0.5 * width,
            "{m:?}: peak at {best}"
        );
        let single = m.natural_hz * (1.0 - 2.0 * m.damping_ratio.powi(2)).sqrt();
        assert!(
            (best - single).abs() <= 2e-3 * width,
            "{}: {best} vs {single}",
            m.damped_hz
        );
    }
}

#[test]
fn eigenvectors_satisfy_the_quadratic_eigenproblem() {
    let check = |model: &LinearModel, modes: &[Mode]| {
        for m in modes {
            for &lambda in &m.eigenvalues {
                let r = relative_residual(model, lambda, &m.shape);
                assert!(r <= 1e-8, "{}: residual {r:e}", m.description);
                assert!(r <= 1e-14, "{}: residual {r:e}", m.description);
            }
            let total: f64 = m.energy_share.iter().sum();
            assert!((total - 1.0).abs() < 1e-12);
            let max = m.energy_share.iter().cloned().fold(0.0, f64::max);
            assert!(m.energy_share[m.dominant_index] >= max * (1.0 - 1e-6));
            assert_eq!(m.shape[m.dominant_index], C64::new(1.0, 0.0));
            assert!(m.residual <= 1e-14);
        }
    };
    for config in [
        Preset::Exp1.config(),
        Preset::Exp2.config(),
        Preset::Exp3.config(),
        {
            let mut c = Preset::Exp1.config();
            c.mesh.source = MeshSource::Derived;
            c.mesh.damping = 0.1;
            c.mesh.damping_model = hdvib::parameters::MeshDampingModel::Ratio;
            c
        },
    ] {
        let model = linear(&config);
        let modes = model.modes();
        assert_eq!(modes.len(), 9);
        check(&model, &modes);
    }
    let c = uncoupled(Preset::Exp1.config());
    let model = Model::unvalidated(&c).unwrap().linear_model().unwrap();
    check(&model, &model.modes());
}

#[test]
fn receptance_is_reciprocal_without_the_rotating_mesh_damping() {
    // mesh.damping = 0 removes the circulatory ±ωn cfc: K = MĀ and C = MC̄ are symmetric and
    // H = (K − ω²M + jωC)⁻¹ = Hᵀ (Maxwell-Betti).
    let mut config = Preset::Exp1.config();
    config.mesh.damping = 0.0;
    let model = linear(&config);
    let k = model.stiffness();
    assert!((&k - k.transpose()).amax() <= 1e-12 * k.amax());
    let c = model.damping();
    assert!((&c - c.transpose()).amax() <= 1e-12 * c.amax());
    for hz in [0.0, 500.0, 1527.0, 6112.45, 7000.0, 8016.4, 30000.0] {
        let h = model.receptance(hz);
        let asym = (&h - h.transpose())
            .iter()
            .map(|v| v.norm())
            .fold(0.0, f64::max);
        let size = h.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(asym <= 1e-10 * size, "{hz} Hz: {asym:e} of {size:e}");
    }
    // With it (exp1), force at xf → yf differs from force at yf → xf: the gyroscopic-like
    // circulatory term is not reciprocal (it is antisymmetric: H_xy ≈ −H_yx off resonance).
    let model = exp1();
    let (xf, yf) = (3, 4);
    for hz in [1000.0, 6112.45, 8016.4] {
        let h = model.receptance(hz);
        let (a, b) = (h[(xf, yf)], h[(yf, xf)]);
        assert!(
            (a + b).norm() < 1e-6 * (a - b).norm(),
            "{hz} Hz: {a} vs {b}"
        );
        assert!(a.norm() > 0.0);
    }
}

#[test]
fn static_limit_is_the_spring_network() {
    let config = Preset::Exp1.config();
    let model = linear(&config);
    // H(0) = (M Ā)⁻¹.
    let h0 = model.receptance(0.0);
    let compliance = model.stiffness().try_inverse().unwrap();
    let err = (0..9)
        .flat_map(|i| (0..9).map(move |j| (i, j)))
        .map(|(i, j)| (h0[(i, j)] - C64::new(compliance[(i, j)], 0.0)).norm())
        .fold(0.0, f64::max);
    assert!(err <= 1e-12 * compliance.amax(), "{err:e}");
    assert!(h0.iter().all(|v| v.im == 0.0));

    // A static force at yf: AveragedSystem's equilibrium with that load.
    let (yf, force) = (4, 10.0);
    let mut load = DVector::zeros(9);
    load[yf] = force / model.masses()[yf];
    let averaged = AveragedSystem {
        stiffness_over_mass: model.stiffness_over_mass().clone(),
        damping_over_mass: model.damping_over_mass().clone(),
        load_over_mass: load,
    };
    let q = averaged.static_displacement().unwrap();
    for i in 0..9 {
        let expected = h0[(i, yf)].re * force;
        assert!((q[i] - expected).abs() <= 1e-12 * q.amax(), "{i}");
    }
    // The spring network of y: yf to ground (kfy), to yw (kwfy, yw to ground by kwy), to yc
    // (the mean mesh stiffness k̄fc = 2⟨kfc sin²ψ⟩, yc to ground by kcy). The circulatory x-y
    // term changes it by (ωn cfc)² / (kx ky) ≈ 1e-15.
    let resolved = hdvib::model::resolve(&config).unwrap();
    let series = |a: f64, b: f64| a * b / (a + b);
    let mean_mesh = config.mesh.stiffness * config.mesh.series[0];
    let stiffness = config.flexspline.support_stiffness[1]
        + series(resolved.rollers.y.mean, config.cam.support_stiffness[1])
        + series(mean_mesh, config.circular_spline.support_stiffness[1]);
    let expected = force / stiffness;
    assert!(
        (q[yf] / expected - 1.0).abs() < 1e-12,
        "{} vs {expected}",
        q[yf]
    );
    // Nothing torsional moves.
    for d in Dof::TORSIONAL {
        assert_eq!(q[d.index()], 0.0);
    }
    assert!(Dof::TRANSLATIONAL.iter().all(|d| q[d.index()].is_finite()));
}

#[test]
fn translation_does_not_drive_torsion() {
    let model = exp1();
    let hz: Vec<f64> = (0..100).map(|k| 400.0 * k as f64).collect();
    for t in Dof::TORSIONAL.map(Dof::index) {
        for x in Dof::TRANSLATIONAL.map(Dof::index) {
            assert!(model
                .frf(x, t, Quantity::Acceleration, &hz)
                .iter()
                .all(|v| v.norm() == 0.0));
            assert!(model
                .frf(t, x, Quantity::Displacement, &hz)
                .iter()
                .all(|v| v.norm() == 0.0));
        }
    }
}
