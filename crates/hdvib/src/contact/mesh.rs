//! Tooth meshing force between the equivalent flexspline (EFS) and the circular spline (CS):
//! paper Sec. 3.1, Eq. 1-6 (docs/model.md §2), as pure quasi-static library code.
//!
//! One meshing zone (the one near the +Y' end of the cam's major axis) is modelled; the other is its
//! centrosymmetric image. Angles `φ` in the zone lag the OY' axis clockwise; tooth positions `θ` are
//! polar angles from OX' in the rotating frame OX'Y' (docs/model.md §0).
//!
//! Interpretations (docs/model.md §2, kept literal):
//! - the tooth pitch is `Δϕ = 2π/nf`; teeth are laid from `φ1 − φ2`, the last one clipped at
//!   `φ1 + φ2` (when the zone is, to 1e-9 relative, a whole number of pitches, no sliver tooth is made);
//! - every tooth, the clipped one included, sits at the middle of its *full* pitch,
//!   `θi = π/2 − (ϕi + Δϕ/2)`;
//! - Eq. 5 is the tangent of the upper branch of the ellipse, so each tooth must have `|xi1| < b`
//!   and `yi1 > 0`; otherwise [`mesh_model`] returns [`MeshError::ToothOutsideEq5Domain`].

use std::f64::consts::{FRAC_PI_2, PI};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Geometry and load of one meshing zone (inputs of paper Eq. 1-6). SI units, angles in radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshGeometry {
    /// Load torque `T` of the drive (N·m) (Eq. 1); each zone carries `T/2`. Paper: 80 N·m.
    pub torque: f64,
    /// Zone centre `φ1` (rad): angle by which the zone's axis AA' lags OY' clockwise (Eq. 1).
    /// Assumed (not given by the paper): 10°.
    pub zone_centre: f64,
    /// Zone half-width `φ2` (rad) (Eq. 1; the paper takes `φ2 ≈ φ3`). Valid: `0 < φ2 ≤ π/2`.
    /// Assumed: 25°.
    pub zone_half_width: f64,
    /// Tooth width `bR` (m) (Eq. 1, 3). Assumed: 8 mm.
    pub tooth_width: f64,
    /// Pitch diameter `dg` of the circular spline (m) (Eq. 1, 3). Paper: 0.0647 m.
    pub pitch_diameter: f64,
    /// Pressure (tooth profile) angle `α` (rad) (Eq. 1, 2, 5). Valid: `0 < α < π/2`. Assumed: 20°.
    pub pressure_angle: f64,
    /// Semi-major axis `a` of the deformed EFS, along OY' (m) (Eq. 5). Paper: 0.031 m.
    pub semi_major: f64,
    /// Semi-minor axis `b` of the deformed EFS, along OX' (m) (Eq. 5). Paper: 0.0285 m.
    pub semi_minor: f64,
    /// Number of flexspline teeth `nf`; the tooth pitch is `Δϕ = 2π/nf` (Eq. 3). Paper: 200.
    pub flexspline_teeth: u32,
    /// Reference deflection `δfc` of the equivalent mesh spring (m) (Eq. 6). Paper: 0.001 m.
    pub reference_deflection: f64,
}

impl MeshGeometry {
    /// The paper's drive with docs/model.md §7's assumed values for what the paper does not give:
    /// T = 80 N·m, φ1 = 10°, φ2 = 25°, bR = 8 mm, dg = 0.0647 m, α = 20°, a = 0.031 m,
    /// b = 0.0285 m, nf = 200, δfc = 0.001 m (φ1, φ2, bR and α are assumptions).
    pub fn assumed() -> Self {
        Self {
            torque: 80.0,
            zone_centre: 10f64.to_radians(),
            zone_half_width: 25f64.to_radians(),
            tooth_width: 0.008,
            pitch_diameter: 0.0647,
            pressure_angle: 20f64.to_radians(),
            semi_major: 0.031,
            semi_minor: 0.0285,
            flexspline_teeth: 200,
            reference_deflection: 0.001,
        }
    }

    /// Peak tangential distributed load `qt,max = π T / (2 φ2 bR dg²)` (Eq. 1) [N/m²].
    pub fn peak_tangential_load(&self) -> f64 {
        PI * self.torque
            / (2.0 * self.zone_half_width * self.tooth_width * self.pitch_diameter.powi(2))
    }

    /// Tangential distributed load `qt(φ) = qt,max cos(π (φ − φ1) / (2 φ2))` inside
    /// `[φ1 − φ2, φ1 + φ2]`, zero outside (Eq. 1) [N/m²].
    pub fn tangential_load(&self, phi: f64) -> f64 {
        let u = phi - self.zone_centre;
        if u.abs() > self.zone_half_width {
            return 0.0;
        }
        self.peak_tangential_load() * (PI * u / (2.0 * self.zone_half_width)).cos()
    }

    /// Radial distributed load `qr = qt tan α` (Eq. 1) [N/m²].
    pub fn radial_load(&self, phi: f64) -> f64 {
        self.tangential_load(phi) * self.pressure_angle.tan()
    }

    /// Normal distributed load `qz = qt / cos α` (Eq. 2) [N/m²].
    pub fn normal_load(&self, phi: f64) -> f64 {
        self.tangential_load(phi) / self.pressure_angle.cos()
    }

    /// Radius of the deformed EFS at polar angle `θ` from OX':
    /// `ρ(θ) = a b / sqrt(a² cos²θ + b² sin²θ)` (Eq. 5) (m).
    pub fn radius_at(&self, theta: f64) -> f64 {
        let (a, b) = (self.semi_major, self.semi_minor);
        a * b / ((a * theta.cos()).powi(2) + (b * theta.sin()).powi(2)).sqrt()
    }

    /// Tooth pitch `Δϕ = 2π/nf` (Eq. 3) (rad).
    pub fn tooth_pitch(&self) -> f64 {
        2.0 * PI / f64::from(self.flexspline_teeth)
    }

    /// Checks every field against its valid range (see [`MeshError`]).
    pub fn validate(&self) -> Result<(), MeshError> {
        let positive = [
            ("torque", self.torque),
            ("tooth_width", self.tooth_width),
            ("pitch_diameter", self.pitch_diameter),
            ("reference_deflection", self.reference_deflection),
            ("semi_minor", self.semi_minor),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(MeshError::NotPositive { field, value });
            }
        }
        if !self.zone_centre.is_finite() {
            return Err(MeshError::NotFinite {
                field: "zone_centre",
                value: self.zone_centre,
            });
        }
        let w = self.zone_half_width;
        if !(w.is_finite() && w > 0.0 && w <= FRAC_PI_2) {
            return Err(MeshError::ZoneHalfWidth { value: w });
        }
        if !(self.semi_major.is_finite() && self.semi_major > self.semi_minor) {
            return Err(MeshError::SemiAxes {
                a: self.semi_major,
                b: self.semi_minor,
            });
        }
        let alpha = self.pressure_angle;
        if !(alpha.is_finite() && alpha > 0.0 && alpha < FRAC_PI_2) {
            return Err(MeshError::PressureAngle { value: alpha });
        }
        if self.flexspline_teeth == 0 {
            return Err(MeshError::NoTeeth);
        }
        Ok(())
    }
}

/// Invalid mesh input, or a tooth/resultant for which Eq. 5-6 are undefined.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeshError {
    /// A quantity of Eq. 1, 3, 5 or 6 that must be positive and finite is not.
    #[error("mesh: `{field}` must be positive and finite, got {value}")]
    NotPositive {
        /// Field name in [`MeshGeometry`].
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A quantity that must be finite is not.
    #[error("mesh: `{field}` must be finite, got {value}")]
    NotFinite {
        /// Field name in [`MeshGeometry`].
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The zone of Eq. 1 must not cover more than half the circumference: `0 < φ2 ≤ π/2`.
    #[error("mesh: `zone_half_width` φ2 must be in (0, π/2] rad (zone 2φ2 ≤ π), got {value}")]
    ZoneHalfWidth {
        /// Offending φ2 (rad).
        value: f64,
    },
    /// Eq. 5 needs an ellipse with the major axis along OY': `a > b > 0`.
    #[error("mesh: semi-axes must satisfy `semi_major` > `semi_minor` > 0, got a = {a}, b = {b}")]
    SemiAxes {
        /// Semi-major axis (m).
        a: f64,
        /// Semi-minor axis (m).
        b: f64,
    },
    /// The pressure angle of Eq. 1-2 and 5 must be in (0, π/2).
    #[error("mesh: `pressure_angle` α must be in (0, π/2) rad, got {value}")]
    PressureAngle {
        /// Offending α (rad).
        value: f64,
    },
    /// The pitch `2π/nf` of Eq. 3 needs at least one tooth.
    #[error("mesh: `flexspline_teeth` nf must be at least 1, got 0")]
    NoTeeth,
    /// Eq. 5 (upper branch of the ellipse) needs `|xi1| < b` and `yi1 > 0` at every tooth.
    #[error(
        "mesh: tooth {tooth} at θ = {theta} rad has x = {x} m, y = {y} m, outside Eq. 5's domain \
         (|x| < b = {b} m, y > 0): move the zone (φ1, φ2) away from the minor axis"
    )]
    ToothOutsideEq5Domain {
        /// Tooth index, 1-based as in the paper.
        tooth: usize,
        /// Tooth polar angle θi (rad).
        theta: f64,
        /// Tooth x coordinate xi1 (m).
        x: f64,
        /// Tooth y coordinate yi1 (m).
        y: f64,
        /// Semi-minor axis b (m).
        b: f64,
    },
    /// The tooth forces cancel, so Eq. 6 defines neither αfc nor rfc.
    #[error("mesh: the resultant force of the zone is zero; Eq. 6 (αfc, rfc) is undefined")]
    ZeroResultant,
}

/// One engaged tooth (Eq. 3-5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ToothForce {
    /// Start `ϕi` of the tooth's pitch, lagging OY' clockwise (rad) (Eq. 3).
    pub start_angle: f64,
    /// End of the tooth's pitch, `min(ϕi + Δϕ, φ1 + φ2)` (rad) (Eq. 3; the last tooth is clipped).
    pub end_angle: f64,
    /// Polar angle `θi = π/2 − (ϕi + Δϕ/2)` from OX' (rad).
    pub angle: f64,
    /// `xi1 = ρ(θi) cos θi` (m) (Eq. 5).
    pub x: f64,
    /// `yi1 = ρ(θi) sin θi` (m) (Eq. 5).
    pub y: f64,
    /// Normal tooth force `fi = ∫ (dg/2) bR qz dϕ` over the pitch (N) (Eq. 3, closed form).
    pub force: f64,
    /// Tangential part `∫ (dg/2) bR qt dϕ = fi cos α` (N) (Eq. 1, 3).
    pub tangential_force: f64,
    /// Force direction `βi = α − arctan(a xi1 / (b sqrt(b² − xi1²)))` from OX' (rad) (Eq. 5).
    pub direction: f64,
}

/// The composed meshing force of one zone and its equivalent spring (Eq. 3-6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshModel {
    /// Engaged teeth, in order from `φ1 − φ2`.
    pub teeth: Vec<ToothForce>,
    /// `Fx1 = Σ fi cos βi` (N) (Eq. 4).
    pub force_x: f64,
    /// `Fy1 = Σ fi sin βi` (N) (Eq. 4).
    pub force_y: f64,
    /// `M1 = Σ (xi1 fi sin βi − yi1 fi cos βi)` (N·m) (Eq. 4).
    pub moment: f64,
    /// `kfc = sqrt(Fx1² + Fy1²) / δfc` (N/m) (Eq. 6).
    pub stiffness: f64,
    /// `αfc = atan2(Fy1, Fx1)`, in OX'Y' (rad) (Eq. 6).
    pub angle: f64,
    /// `rfc = |M1| / (kfc δfc)` (m) (Eq. 6).
    pub radius: f64,
    /// `(dg/2) Σ ∫ (dg/2) bR qt dϕ` (N·m): the torque of the tangential load (Eq. 1); equals `T/2`.
    pub tangential_torque: f64,
}

impl MeshModel {
    /// Magnitude of the zone's resultant, `sqrt(Fx1² + Fy1²) = kfc δfc` (N) (Eq. 4, 6).
    pub fn resultant(&self) -> f64 {
        self.force_x.hypot(self.force_y)
    }
}

/// `∫_{s}^{e} cos(π (φ − φ1) / (2 φ2)) dφ`, in closed form and without cancellation.
fn cosine_integral(g: &MeshGeometry, s: f64, e: f64) -> f64 {
    let k = PI / (2.0 * g.zone_half_width);
    let us = k * (s - g.zone_centre);
    let ue = k * (e - g.zone_centre);
    // sin ue − sin us = 2 cos((ue + us)/2) sin((ue − us)/2)
    2.0 * (0.5 * (ue + us)).cos() * (0.5 * (ue - us)).sin() / k
}

/// Builds the meshing model of one zone: the tooth forces (Eq. 1-3), their positions and directions
/// (Eq. 5), their composition (Eq. 4) and the equivalent spring (Eq. 6).
///
/// Errors: invalid geometry ([`MeshGeometry::validate`]), a tooth outside Eq. 5's domain, or a zero
/// resultant.
pub fn mesh_model(g: &MeshGeometry) -> Result<MeshModel, MeshError> {
    g.validate()?;
    let (a, b) = (g.semi_major, g.semi_minor);
    let alpha = g.pressure_angle;
    let pitch = g.tooth_pitch();
    let zone_start = g.zone_centre - g.zone_half_width;
    let zone_end = g.zone_centre + g.zone_half_width;
    let ratio = 2.0 * g.zone_half_width / pitch;
    // Whole pitches to 1e-9 relative do not leave a sliver tooth.
    let count = ((ratio * (1.0 - 1e-9)).ceil() as usize).max(1);
    let scale = 0.5 * g.pitch_diameter * g.tooth_width * g.peak_tangential_load();

    let mut teeth = Vec::with_capacity(count);
    let (mut fx, mut fy, mut m1, mut torque) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..count {
        let start = zone_start + i as f64 * pitch;
        let end = if i + 1 == count {
            zone_end
        } else {
            (start + pitch).min(zone_end)
        };
        let tangential_force = scale * cosine_integral(g, start, end);
        let force = tangential_force / alpha.cos();
        let theta = FRAC_PI_2 - (start + 0.5 * pitch);
        let rho = g.radius_at(theta);
        let (x, y) = (rho * theta.cos(), rho * theta.sin());
        let root = b * b - x * x;
        if !(root > 0.0 && y > 0.0) {
            return Err(MeshError::ToothOutsideEq5Domain {
                tooth: i + 1,
                theta,
                x,
                y,
                b,
            });
        }
        let direction = alpha - (a * x / (b * root.sqrt())).atan();
        let (s, c) = direction.sin_cos();
        fx += force * c;
        fy += force * s;
        m1 += x * force * s - y * force * c;
        torque += 0.5 * g.pitch_diameter * tangential_force;
        teeth.push(ToothForce {
            start_angle: start,
            end_angle: end,
            angle: theta,
            x,
            y,
            force,
            tangential_force,
            direction,
        });
    }
    let resultant = fx.hypot(fy);
    if resultant.is_nan() || resultant <= 0.0 {
        return Err(MeshError::ZeroResultant);
    }
    let stiffness = resultant / g.reference_deflection;
    Ok(MeshModel {
        teeth,
        force_x: fx,
        force_y: fy,
        moment: m1,
        stiffness,
        angle: fy.atan2(fx),
        radius: m1.abs() / (stiffness * g.reference_deflection),
        tangential_torque: torque,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(x: f64, y: f64) -> f64 {
        (x - y).abs() / y.abs()
    }

    /// Composite Simpson's rule with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, s: f64, e: f64, n: usize) -> f64 {
        let h = (e - s) / n as f64;
        let mut sum = f(s) + f(e);
        for k in 1..n {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * f(s + k as f64 * h);
        }
        sum * h / 3.0
    }

    #[test]
    fn closed_form_tooth_force_matches_quadrature() {
        for g in [
            MeshGeometry::assumed(),
            MeshGeometry {
                zone_centre: -5f64.to_radians(),
                zone_half_width: 13.3f64.to_radians(),
                flexspline_teeth: 37,
                ..MeshGeometry::assumed()
            },
        ] {
            let m = mesh_model(&g).unwrap();
            let c = 0.5 * g.pitch_diameter * g.tooth_width;
            for t in &m.teeth {
                let q = simpson(|p| c * g.normal_load(p), t.start_angle, t.end_angle, 2000);
                assert!(rel(t.force, q) < 1e-10, "{} vs {}", t.force, q);
                let qt = simpson(
                    |p| c * g.tangential_load(p),
                    t.start_angle,
                    t.end_angle,
                    2000,
                );
                assert!(rel(t.tangential_force, qt) < 1e-10);
            }
            // the teeth tile the zone exactly, the last one clipped
            let last = m.teeth.last().unwrap();
            assert_eq!(last.end_angle, g.zone_centre + g.zone_half_width);
            assert!(last.end_angle - last.start_angle <= g.tooth_pitch() * (1.0 + 1e-12));
            assert_eq!(m.teeth[0].start_angle, g.zone_centre - g.zone_half_width);
        }
    }

    #[test]
    fn tooth_count_and_whole_pitch_zone() {
        let g = MeshGeometry::assumed();
        // 50° zone, 1.8° pitch: 27.78 pitches -> 28 teeth, the last clipped
        assert_eq!(mesh_model(&g).unwrap().teeth.len(), 28);
        // exactly 10 pitches: no sliver 11th tooth
        let g = MeshGeometry {
            zone_half_width: 5.0 * g.tooth_pitch(),
            ..g
        };
        assert_eq!(mesh_model(&g).unwrap().teeth.len(), 10);
    }

    #[test]
    fn tangential_load_carries_half_the_torque() {
        for (t, w) in [(80.0, 25.0), (3.5, 7.0), (1000.0, 90.0)] {
            let g = MeshGeometry {
                torque: t,
                zone_half_width: f64::to_radians(w),
                zone_centre: if w > 60.0 { 0.0 } else { 10f64.to_radians() },
                ..MeshGeometry::assumed()
            };
            // the widest zone, 180° centred on OY', still keeps every tooth midpoint in y > 0
            let m = mesh_model(&g).unwrap();
            assert!(rel(m.tangential_torque, 0.5 * t) < 1e-12);
        }
        let m = mesh_model(&MeshGeometry::assumed()).unwrap();
        assert!(rel(m.tangential_torque, 40.0) < 1e-12);
        let alpha = MeshGeometry::assumed().pressure_angle;
        for t in &m.teeth {
            assert!(rel(t.tangential_force, t.force * alpha.cos()) < 1e-14);
        }
    }

    #[test]
    fn stiffness_linear_in_torque_angle_and_radius_not() {
        let g1 = MeshGeometry::assumed();
        let g2 = MeshGeometry {
            torque: 2.0 * g1.torque,
            ..g1
        };
        let (m1, m2) = (mesh_model(&g1).unwrap(), mesh_model(&g2).unwrap());
        assert!(rel(m2.stiffness / m1.stiffness, 2.0) < 1e-12);
        assert!(rel(m2.angle, m1.angle) < 1e-12);
        assert!(rel(m2.radius, m1.radius) < 1e-12);
    }

    #[test]
    fn assumed_defaults_numbers_and_bounds() {
        let g = MeshGeometry::assumed();
        let m = mesh_model(&g).unwrap();
        let resultant = m.resultant();
        println!(
            "teeth {} Fx1 {} Fy1 {} M1 {} |F| {} kfc {} alpha_fc {} r_fc {}",
            m.teeth.len(),
            m.force_x,
            m.force_y,
            m.moment,
            resultant,
            m.stiffness,
            m.angle,
            m.radius
        );
        // Eq. 6 self-consistency
        assert!(rel(m.stiffness * g.reference_deflection, resultant) < 1e-14);
        assert!(
            rel(
                m.stiffness * g.reference_deflection * m.angle.cos(),
                m.force_x
            ) < 1e-12
        );
        assert!(
            rel(
                m.stiffness * g.reference_deflection * m.angle.sin(),
                m.force_y
            ) < 1e-12
        );
        assert!(
            rel(
                m.stiffness * g.reference_deflection * m.radius,
                m.moment.abs()
            ) < 1e-12
        );
        // |r × F| ≤ |r||F|: rfc is at most the largest tooth radius
        let rmax = m.teeth.iter().map(|t| t.x.hypot(t.y)).fold(0.0, f64::max);
        assert!(m.radius <= rmax, "rfc {} > max radius {}", m.radius, rmax);
        // the resultant is at most the sum of tooth forces
        let sum: f64 = m.teeth.iter().map(|t| t.force).sum();
        assert!(resultant <= sum);
        // docs/model.md §2: about 1.28 kN per zone and rfc ≈ 0.030 m with the assumed defaults
        assert!(rel(resultant, 1280.0) < 0.05, "resultant {resultant}");
        assert!(rel(m.radius, 0.030) < 0.05, "rfc {}", m.radius);
        // serialisable
        let json = serde_json::to_string(&m).unwrap();
        let back: MeshModel = serde_json::from_str(&json).unwrap();
        assert_eq!(back.teeth.len(), m.teeth.len());
    }

    #[test]
    fn tooth_geometry_follows_eq5() {
        let g = MeshGeometry::assumed();
        let m = mesh_model(&g).unwrap();
        for t in &m.teeth {
            // on the ellipse x²/b² + y²/a² = 1
            let e = (t.x / g.semi_minor).powi(2) + (t.y / g.semi_major).powi(2);
            assert!((e - 1.0).abs() < 1e-12);
            // βi − α is the tangent's angle: slope dy/dx = −a² x / (b² y) = −a x / (b sqrt(b² − x²))
            let slope = -(g.semi_major / g.semi_minor).powi(2) * t.x / t.y;
            assert!(((t.direction - g.pressure_angle).tan() - slope).abs() < 1e-9);
        }
        // ρ(0) = b, ρ(π/2) = a
        assert!(rel(g.radius_at(0.0), g.semi_minor) < 1e-15);
        assert!(rel(g.radius_at(FRAC_PI_2), g.semi_major) < 1e-15);
    }

    #[test]
    fn bad_input_gives_the_right_error() {
        let g = MeshGeometry::assumed();
        let cases: Vec<(MeshGeometry, MeshError)> = vec![
            (
                MeshGeometry { torque: 0.0, ..g },
                MeshError::NotPositive {
                    field: "torque",
                    value: 0.0,
                },
            ),
            (
                MeshGeometry {
                    tooth_width: -1.0,
                    ..g
                },
                MeshError::NotPositive {
                    field: "tooth_width",
                    value: -1.0,
                },
            ),
            (
                MeshGeometry {
                    pitch_diameter: 0.0,
                    ..g
                },
                MeshError::NotPositive {
                    field: "pitch_diameter",
                    value: 0.0,
                },
            ),
            (
                MeshGeometry {
                    reference_deflection: -0.001,
                    ..g
                },
                MeshError::NotPositive {
                    field: "reference_deflection",
                    value: -0.001,
                },
            ),
            (
                MeshGeometry {
                    zone_half_width: 1.6,
                    ..g
                },
                MeshError::ZoneHalfWidth { value: 1.6 },
            ),
            (
                MeshGeometry {
                    zone_half_width: 0.0,
                    ..g
                },
                MeshError::ZoneHalfWidth { value: 0.0 },
            ),
            (
                MeshGeometry {
                    semi_major: 0.0285,
                    ..g
                },
                MeshError::SemiAxes {
                    a: 0.0285,
                    b: 0.0285,
                },
            ),
            (
                MeshGeometry {
                    pressure_angle: 0.0,
                    ..g
                },
                MeshError::PressureAngle { value: 0.0 },
            ),
            (
                MeshGeometry {
                    pressure_angle: FRAC_PI_2,
                    ..g
                },
                MeshError::PressureAngle { value: FRAC_PI_2 },
            ),
            (
                MeshGeometry {
                    flexspline_teeth: 0,
                    ..g
                },
                MeshError::NoTeeth,
            ),
        ];
        for (bad, want) in cases {
            assert_eq!(mesh_model(&bad).unwrap_err(), want);
        }
        assert!(matches!(
            mesh_model(&MeshGeometry {
                zone_centre: f64::NAN,
                ..g
            }),
            Err(MeshError::NotFinite {
                field: "zone_centre",
                ..
            })
        ));
        assert!(matches!(
            mesh_model(&MeshGeometry {
                torque: f64::INFINITY,
                ..g
            }),
            Err(MeshError::NotPositive {
                field: "torque",
                ..
            })
        ));
        // a zone reaching past the minor axis (φ up to 100°): Eq. 5 undefined, error names the tooth
        let e = mesh_model(&MeshGeometry {
            zone_centre: 75f64.to_radians(),
            ..g
        })
        .unwrap_err();
        match e {
            MeshError::ToothOutsideEq5Domain { tooth, theta, .. } => {
                assert!(tooth > 1);
                assert!(theta <= 0.0);
                assert!(e.to_string().contains(&format!("tooth {tooth}")));
            }
            other => panic!("unexpected {other}"),
        }
    }
}
