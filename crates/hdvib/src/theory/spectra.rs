//! The line spectra of the paper's theory (docs/model.md §6, paper Sec. 4.3, Eq. 33-43, Fig. 10-11),
//! built from the very coefficients the simulator uses.
//!
//! For the y direction (the accelerometer's, and the paper's, Eq. 31-32) the excitations of the
//! EFS are `f1 = kfc(t)·e(t)·sin ψ`, `f2 = (cos 2ψ − 1)·kfc(t)·(yf − yc)` and
//! `f3 = kwfy(t)·(yw − yf)`, `ψ = 2π fn t − αfc`, `e = efc1 − efc2` (docs/model.md §5). Their spectra:
//!
//! - `Kfc` (Eq. 35): the mean at 0 and `(km/2)·e^{±jψm}` at `±m·fc`;
//! - `E` (Eq. 36-37): odd multiples of fn (the EFS eccentricity) and of fn − fc (the CS's);
//! - `S`: the lines of `sin ψ`, `∓(j/2)·e^{∓jαfc}` at `±fn`;
//! - `Xe = E ∗ S` (Eq. 38): the carriers `n·fn`, `n·fn − (n − 1)·fc`, `n·fn − (n + 1)·fc`,
//!   n even (n = 0 included: DC and fc);
//! - `F1 = Kfc ∗ Xe` (Eq. 34): those carriers with sidebands `± k·fc`, k up to Kfc's order;
//! - `Kwfy` (Eq. 43): the mean and even multiples of fn;
//! - `C2`: the lines of `cos 2ψ − 1`, `½·e^{∓2jαfc}` at `±2fn` and `−1` at 0;
//! - `F2 = Kfc ∗ F1 ∗ C2` (Eq. 41) and `F3 = F1 ∗ Kwfy` (Eq. 42).
//!
//! F2 and F3 are the paper's *formal* products: the paper lets yf carry F1's lines (a response
//! "shows the same features as F1", Sec. 4.3.2), so these say *which frequencies* the feedback
//! excitations hold, not their size; their unit is N²/m (N/m times N). Weighting the lines by
//! the model's frequency response is [`crate::theory::predict`]'s business.
//!
//! The x direction swaps `sin ψ` for `cos ψ` (S), `cos 2ψ − 1` for `−(cos 2ψ + 1)` (C2, from
//! the x row of the mesh force, `−2kfc (xf − xc) cos²ψ`), and kwfy for kwfx: the same
//! frequencies with other amplitudes (docs/model.md §6, last bullet).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::excitation::Slot;
use crate::lines::{Line, LineSpectrum, Origin};
use crate::model::Model;

/// Which translational direction of the EFS the excitations are projected on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// y: `S = sin ψ`, `C2 = cos 2ψ − 1`, kwfy (the paper's Eq. 31-32, the accelerometer's
    /// vertical axis). The default.
    #[default]
    Y,
    /// x: `S = cos ψ`, `C2 = −(cos 2ψ + 1)`, kwfx.
    X,
}

impl Direction {
    /// `"y"` or `"x"`.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Y => "y",
            Direction::X => "x",
        }
    }
}

/// Options of [`Model::theory`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TheoryOptions {
    /// The direction of the projection (default [`Direction::Y`]).
    pub direction: Direction,
    /// Lines closer than this are one line, Hz; `None` (the default) is `1e-9·fn`, far below the
    /// spacing of distinct lines (fc/q, see [`Model::theory`]) and far above the rounding of sums
    /// of frequencies. Must be below a quarter of that spacing.
    pub merge_tolerance_hz: Option<f64>,
    /// Lines below this fraction of their spectrum's largest line are dropped from the results
    /// (after all products are formed, so the pruning never changes the lines it keeps); 0 (the
    /// default) keeps every nonzero line. In [0, 1).
    pub prune_relative: f64,
}

impl Default for TheoryOptions {
    fn default() -> Self {
        TheoryOptions {
            direction: Direction::Y,
            merge_tolerance_hz: None,
            prune_relative: 0.0,
        }
    }
}

/// The default merge tolerance as a fraction of fn.
pub const DEFAULT_MERGE_TOLERANCE: f64 = 1e-9;

/// Why [`Model::theory`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    /// The theory does not cover this drive.
    #[error("{0}")]
    Unsupported(String),
    /// An option out of range.
    #[error("{option} = {value}: {expected}")]
    Option {
        /// The option's name.
        option: &'static str,
        /// The value given.
        value: f64,
        /// What would be valid.
        expected: String,
    },
}

/// The line spectra of the paper's theory for one drive (see the module docs). Lines of every
/// spectrum are two-sided ([`LineSpectrum`]), frequencies exactly `n·fn + b·fc` of their origins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TheorySpectra {
    /// Input frequency fn, Hz.
    pub input_hz: f64,
    /// Output frequency fc, Hz.
    pub output_hz: f64,
    /// Mesh spring angle αfc, rad.
    pub mesh_angle: f64,
    /// The direction of S, C2 and the roller stiffness.
    pub direction: Direction,
    /// Kfc: the mesh stiffness kfc(t), N/m (Eq. 35).
    pub kfc: LineSpectrum,
    /// E: the relative installation error `e = efc1 − efc2`, m (Eq. 36-37).
    pub e: LineSpectrum,
    /// S: the lines of `sin ψ` (y) or `cos ψ` (x), dimensionless.
    pub s: LineSpectrum,
    /// Xe = E ∗ S: the projected error `e·sin ψ` (y) or `e·cos ψ` (x), m (Eq. 38).
    pub xe: LineSpectrum,
    /// F1 = Kfc ∗ Xe: the cyclic load and eccentricity excitation `kfc·e·sin ψ`, N (Eq. 34).
    pub f1: LineSpectrum,
    /// Kwfy (y) or Kwfx (x): the roller stiffness, N/m (Eq. 43).
    pub kwf: LineSpectrum,
    /// C2: the lines of `cos 2ψ − 1` (y) or `−(cos 2ψ + 1)` (x), dimensionless.
    pub c2: LineSpectrum,
    /// F2 = Kfc ∗ F1 ∗ C2: which frequencies the mesh feedback holds; formal, N²/m (Eq. 41).
    pub f2: LineSpectrum,
    /// F3 = F1 ∗ Kwfy: which frequencies the roller feedback holds; formal, N²/m (Eq. 42).
    pub f3: LineSpectrum,
}

/// One spectrum of [`TheorySpectra`] with its name, unit and meaning (for tables and files).
#[derive(Debug, Clone, Copy)]
pub struct NamedSpectrum<'a> {
    /// Short name, also the file stem of `hdvib theory`: `kfc`, `e`, `s`, `xe`, `f1`, `kwfy` (or
    /// `kwfx`), `c2`, `f2`, `f3`.
    pub name: &'static str,
    /// Unit of the coefficients.
    pub unit: &'static str,
    /// What it is, with the paper's equation.
    pub meaning: &'static str,
    /// The lines.
    pub spectrum: &'a LineSpectrum,
}

impl TheorySpectra {
    /// Every spectrum with its name, unit and meaning, in the order of the paper's Fig. 10-11
    /// (Kfc, E, S, Xe, F1, Kwf, C2, F2, F3).
    pub fn named(&self) -> [NamedSpectrum<'_>; 9] {
        let y = self.direction == Direction::Y;
        let n = |name, unit, meaning, spectrum| NamedSpectrum {
            name,
            unit,
            meaning,
            spectrum,
        };
        [
            n("kfc", "N/m", "Kfc: mesh stiffness kfc(t) (Eq. 35, Fig. 10a)", &self.kfc),
            n(
                "e",
                "m",
                "E: relative installation error efc1 - efc2 (Eq. 36-37, Fig. 10b)",
                &self.e,
            ),
            n(
                "s",
                "1",
                if y {
                    "S: sin(2 pi fn t - alpha_fc), the y projection of the mesh direction"
                } else {
                    "S: cos(2 pi fn t - alpha_fc), the x projection of the mesh direction"
                },
                &self.s,
            ),
            n(
                "xe",
                "m",
                "Xe = E * S: projected installation error (Eq. 38, Fig. 10c)",
                &self.xe,
            ),
            n(
                "f1",
                "N",
                "F1 = Kfc * Xe: cyclic load and eccentricity excitation (Eq. 34, Fig. 10d)",
                &self.f1,
            ),
            if y {
                n(
                    "kwfy",
                    "N/m",
                    "Kwfy: roller stiffness kwfy(t) (Eq. 43, Fig. 11a)",
                    &self.kwf,
                )
            } else {
                n(
                    "kwfx",
                    "N/m",
                    "Kwfx: roller stiffness kwfx(t) (the x analogue of Eq. 43)",
                    &self.kwf,
                )
            },
            n(
                "c2",
                "1",
                if y {
                    "C2: cos(2 psi) - 1, the factor of the mesh feedback in y"
                } else {
                    "C2: -(cos(2 psi) + 1), the factor of the mesh feedback in x"
                },
                &self.c2,
            ),
            n(
                "f2",
                "N^2/m",
                "F2 = Kfc * F1 * C2: frequencies of the mesh feedback (formal product, Eq. 41, Fig. 11b)",
                &self.f2,
            ),
            n(
                "f3",
                "N^2/m",
                if y {
                    "F3 = F1 * Kwfy: frequencies of the roller feedback (formal product, Eq. 42, Fig. 11c)"
                } else {
                    "F3 = F1 * Kwfx: frequencies of the roller feedback (formal product, x analogue of Eq. 42)"
                },
                &self.f3,
            ),
        ]
    }
}

/// The line of `sin ψ`'s kind: coefficient `c` at `+order·fn` (origin `(order, 0)`) and its
/// conjugate at `−order·fn`.
fn rotation_pair(input_hz: f64, order: i32, c: Complex<f64>) -> Vec<Line> {
    let hz = f64::from(order) * input_hz;
    vec![
        Line {
            hz,
            amplitude: c,
            origin: Origin::new(order, 0),
        },
        Line {
            hz: -hz,
            amplitude: c.conj(),
            origin: Origin::new(-order, 0),
        },
    ]
}

impl Model {
    /// The theory's line spectra of this model (see the module docs).
    ///
    /// The coefficients are exactly the simulator's: the lines of its excitation's slots
    /// ([`crate::excitation::Excitation::lines`]). Kfc is the mesh stiffness (fundamental fc,
    /// origin `(0, 1)`); E is the zone difference of the installation errors, `(ef1 − ef2) + (ec1
    /// − ec2)` (flexspline: fundamental fn, origin `(1, 0)`; circular spline: fn − fc, origin
    /// `(1, −1)`), so the orders that cancel in a centrosymmetric drive cancel exactly; the roller
    /// stiffness is kwfy (or kwfx) (fundamental 2fn, origin `(2, 0)`).
    ///
    /// Errors: a merge tolerance that is not below a quarter of the spacing `fc/q` of distinct
    /// lines (`fn/fc = p/q` in lowest terms, docs/model.md §1), or a pruning fraction outside
    /// [0, 1).
    pub fn theory(&self, options: &TheoryOptions) -> Result<TheorySpectra, TheoryError> {
        let kinematics = self.kinematics();
        if !self.excitation().is_periodic() {
            return Err(TheoryError::Unsupported(
                "the line-spectrum theory is for a constant speed and a periodic load; with \
                 operation.speed varying or an operation.load_table, simulate and analyse the \
                 record (hdvib orders, hdvib spectrogram)"
                    .to_string(),
            ));
        }
        if self.has_faults() {
            return Err(TheoryError::Unsupported(
                "the line-spectrum theory (paper Sec. 4.3, docs/model.md §6) is stated for the \
                 healthy drive; with [[faults]] simulate, and compare with hdvib features \
                 (its fault frequencies)"
                    .to_string(),
            ));
        }
        if !kinematics.output_same_direction {
            return Err(TheoryError::Unsupported(
                "the line-spectrum theory (paper Sec. 4.3, docs/model.md §6) is stated for the \
                 flexspline-fixed drive; with drive.fixed = \"circular_spline\" simulate, and \
                 compare with hdvib features --fixed circular-spline"
                    .to_string(),
            ));
        }
        let spacing = kinematics.output_hz / kinematics.output_revolutions_per_period as f64;
        let tolerance = options
            .merge_tolerance_hz
            .unwrap_or(DEFAULT_MERGE_TOLERANCE * kinematics.input_hz);
        if !(tolerance.is_finite() && tolerance >= 0.0 && tolerance < 0.25 * spacing) {
            return Err(TheoryError::Option {
                option: "merge_tolerance_hz",
                value: tolerance,
                expected: format!(
                    "a tolerance >= 0 Hz and below a quarter of the spacing of distinct lines, {:.6e} Hz",
                    0.25 * spacing
                ),
            });
        }
        let prune = options.prune_relative;
        if !(0.0..1.0).contains(&prune) {
            return Err(TheoryError::Option {
                option: "prune_relative",
                value: prune,
                expected: "a fraction in [0, 1) of each spectrum's largest line".to_string(),
            });
        }
        let ex = self.excitation();
        let (fin, fout, alpha) = (ex.input_hz(), ex.output_hz(), ex.mesh_angle());

        let kfc = ex.lines(Slot::MeshStiffness, tolerance);
        let e = ex.lines(Slot::ErrorDifference, tolerance);
        let (sa, ca) = alpha.sin_cos();
        let (s2a, c2a) = (2.0 * alpha).sin_cos();
        let (s_line, c2_line, roller) = match options.direction {
            // sin(θ − α) = (e^{j(θ−α)} − e^{−j(θ−α)})/(2j): −(j/2)e^{−jα} at +fn.
            // cos(2θ − 2α) − 1: ½e^{−2jα} at +2fn.
            Direction::Y => (
                Complex::new(-0.5 * sa, -0.5 * ca),
                Complex::new(0.5 * c2a, -0.5 * s2a),
                Slot::RollerY,
            ),
            // cos(θ − α): ½e^{−jα} at +fn; −(cos(2θ − 2α) + 1): −½e^{−2jα} at +2fn.
            Direction::X => (
                Complex::new(0.5 * ca, -0.5 * sa),
                Complex::new(-0.5 * c2a, 0.5 * s2a),
                Slot::RollerX,
            ),
        };
        let s = LineSpectrum::new(rotation_pair(fin, 1, s_line));
        let mut c2_lines = rotation_pair(fin, 2, c2_line);
        c2_lines.extend(LineSpectrum::constant(-1.0).lines);
        let c2 = LineSpectrum::new(c2_lines);
        let kwf = ex.lines(roller, tolerance);

        let xe = e.convolve(&s, tolerance);
        let f1 = kfc.convolve(&xe, tolerance);
        let f2 = kfc.convolve(&f1, tolerance).convolve(&c2, tolerance);
        let f3 = f1.convolve(&kwf, tolerance);
        let finish = |l: LineSpectrum| l.retuned(fin, fout).pruned(prune);
        Ok(TheorySpectra {
            input_hz: fin,
            output_hz: fout,
            mesh_angle: alpha,
            direction: options.direction,
            kfc: finish(kfc),
            e: finish(e),
            s: finish(s),
            xe: finish(xe),
            f1: finish(f1),
            kwf: finish(kwf),
            c2: finish(c2),
            f2: finish(f2),
            f3: finish(f3),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::Preset;

    fn exp1() -> Model {
        Model::new(&Preset::Exp1.config()).unwrap()
    }

    #[test]
    fn refuses_a_circular_spline_fixed_drive_and_bad_options() {
        let mut c = Preset::Exp1.config();
        c.drive.fixed = crate::parameters::FixedPart::CircularSpline;
        let e = Model::new(&c)
            .unwrap()
            .theory(&TheoryOptions::default())
            .unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("the line-spectrum theory (paper Sec. 4.3, docs/model.md §6) is stated for the flexspline-fixed drive"),
            "{text}"
        );
        assert_eq!(text.lines().count(), 1);
        let model = Model::new(&Preset::Exp1.config()).unwrap();
        for (tol, prune) in [
            (Some(1.0), 0.0),
            (Some(-1e-9), 0.0),
            (None, 1.0),
            (None, -0.1),
        ] {
            let o = TheoryOptions {
                merge_tolerance_hz: tol,
                prune_relative: prune,
                ..TheoryOptions::default()
            };
            assert!(matches!(model.theory(&o), Err(TheoryError::Option { .. })));
        }
    }

    #[test]
    fn spectra_are_conjugate_symmetric_with_exact_frequencies() {
        let t = exp1().theory(&TheoryOptions::default()).unwrap();
        for named in t.named() {
            for l in &named.spectrum.lines {
                assert_eq!(l.hz, l.origin.hz(t.input_hz, t.output_hz), "{}", named.name);
                let conj = named
                    .spectrum
                    .find(l.origin.conjugate())
                    .unwrap_or_else(|| panic!("{}: no conjugate of {:?}", named.name, l.origin));
                assert!(
                    (conj.amplitude - l.amplitude.conj()).norm()
                        <= 1e-15 * named.spectrum.max_amplitude(),
                    "{}: {:?}",
                    named.name,
                    l.origin
                );
            }
        }
    }

    #[test]
    fn pruning_keeps_the_large_lines_only() {
        let all = exp1().theory(&TheoryOptions::default()).unwrap();
        let o = TheoryOptions {
            prune_relative: 1e-3,
            ..TheoryOptions::default()
        };
        let some = exp1().theory(&o).unwrap();
        assert!(some.f1.len() < all.f1.len());
        let floor = 1e-3 * all.f1.max_amplitude();
        for l in &all.f1.lines {
            assert_eq!(
                some.f1.find(l.origin).is_some(),
                l.amplitude.norm() >= floor,
                "{:?}",
                l.origin
            );
        }
    }
}
