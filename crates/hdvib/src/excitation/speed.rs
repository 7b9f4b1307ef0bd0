//! The wave generator's speed profile: its speed `ωn(t)` and angle `φw(t) = ∫₀ᵗ ωn dt`
//! (docs/model.md §1.1). A run-up, a table of `(time, rpm)`, or a robot joint's point-to-point
//! move, repeated; each is a chain of pieces on which the speed is a polynomial in time (at most
//! cubic), so the angle is its exact integral.

use std::f64::consts::TAU;

use crate::error::ConfigError;

/// rpm to rad/s.
const RPM: f64 = TAU / 60.0;

/// How the speed changes between two speeds in a point-to-point move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MoveShape {
    /// Constant acceleration: the speed is linear in time (infinite jerk at the corners).
    Trapezoid,
    /// The speed follows a smoothstep `3s² − 2s³` over the same time as the trapezoid's, so the
    /// acceleration starts and ends at zero (its peak is 1.5 times the mean).
    SCurve,
}

/// A point-to-point move of a robot joint, repeated for the record: accelerate to `cruise_rpm`,
/// cruise, decelerate to rest, dwell; then, with `return_stroke`, the same at `−cruise_rpm`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Move {
    /// Cruise speed of the wave generator, rpm (> 0).
    pub cruise_rpm: f64,
    /// Mean acceleration from rest to cruise, rpm/s (> 0).
    pub acceleration: f64,
    /// Mean deceleration from cruise to rest, rpm/s (> 0; absent: `acceleration`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deceleration: Option<f64>,
    /// Time at cruise speed, s (>= 0).
    pub cruise: f64,
    /// Time at rest after each stroke, s (>= 0).
    pub dwell: f64,
    /// A return stroke at the reversed speed after the dwell (false).
    #[serde(default)]
    pub return_stroke: bool,
    /// Shape of the speed changes ("trapezoid").
    #[serde(default = "trapezoid")]
    pub shape: MoveShape,
}

fn trapezoid() -> MoveShape {
    MoveShape::Trapezoid
}

/// One piece: from `start`, `ω(τ) = c[0] + c[1] τ + c[2] τ² + c[3] τ³` (rad/s, `τ = t − start`),
/// with the angle `angle` at `start`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    start: f64,
    angle: f64,
    c: [f64; 4],
}

impl Piece {
    fn speed(&self, tau: f64) -> f64 {
        self.c[0] + tau * (self.c[1] + tau * (self.c[2] + tau * self.c[3]))
    }
    fn angle(&self, tau: f64) -> f64 {
        self.angle
            + tau
                * (self.c[0]
                    + tau * (self.c[1] / 2.0 + tau * (self.c[2] / 3.0 + tau * self.c[3] / 4.0)))
    }
}

/// A speed profile of the wave generator (input): the speed and the angle at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    pieces: Vec<Piece>,
    /// The time the pieces cover, s: the end of the last.
    end: f64,
    /// Whether the profile repeats with period `end` (a move) or holds its last speed.
    repeats: bool,
    /// The angle one period advances, rad.
    period_angle: f64,
}

impl SpeedProfile {
    /// A linear run-up (or run-down) from `from_rpm` to `to_rpm` over `duration` s.
    pub fn ramp(from_rpm: f64, to_rpm: f64, duration: f64) -> Result<Self, ConfigError> {
        let bad = |v: String, e: &str| ConfigError::invalid("operation.speed", v, e);
        if !(from_rpm.is_finite() && to_rpm.is_finite()) {
            return Err(bad(
                format!("{{ ramp = [{from_rpm}, {to_rpm}] }}"),
                "the ramp's speeds must be finite, rpm",
            ));
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(bad(
                format!("{{ duration = {duration} }}"),
                "the ramp's duration must be > 0, s",
            ));
        }
        Self::table(&[(0.0, from_rpm), (duration, to_rpm)])
    }

    /// Linear between the points `(time s, rpm)`, which start at time 0 and rise strictly.
    pub fn table(points: &[(f64, f64)]) -> Result<Self, ConfigError> {
        // The checks of any table in time (from 0, rising, finite).
        TimeTable::new(points)
            .map_err(|e| ConfigError::invalid("operation.speed", "{ table = [...] }", e))?;
        let mut pieces = Vec::with_capacity(points.len() - 1);
        let mut angle = 0.0;
        for w in points.windows(2) {
            let ((t0, r0), (t1, r1)) = (w[0], w[1]);
            let piece = Piece {
                start: t0,
                angle,
                c: [r0 * RPM, (r1 - r0) * RPM / (t1 - t0), 0.0, 0.0],
            };
            angle = piece.angle(t1 - t0);
            pieces.push(piece);
        }
        Ok(SpeedProfile {
            end: points[points.len() - 1].0,
            pieces,
            repeats: false,
            period_angle: 0.0,
        })
    }

    /// The point-to-point move `m`, repeated.
    pub fn point_to_point(m: &Move) -> Result<Self, ConfigError> {
        let positive = |v: f64, name: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(ConfigError::invalid(
                    "operation.speed",
                    format!("{{ move = {{ {name} = {v} }} }}"),
                    format!("{name} must be > 0"),
                ))
            }
        };
        let non_negative = |v: f64, name: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(ConfigError::invalid(
                    "operation.speed",
                    format!("{{ move = {{ {name} = {v} }} }}"),
                    format!("{name} must be >= 0, s"),
                ))
            }
        };
        let v = positive(m.cruise_rpm, "cruise_rpm")? * RPM;
        let t_acc = v / (positive(m.acceleration, "acceleration")? * RPM);
        let t_dec = v / (positive(m.deceleration.unwrap_or(m.acceleration), "deceleration")? * RPM);
        let (cruise, dwell) = (
            non_negative(m.cruise, "cruise")?,
            non_negative(m.dwell, "dwell")?,
        );
        let mut pieces = Vec::new();
        let mut t = 0.0;
        let mut angle = 0.0;
        let mut push = |duration: f64, c: [f64; 4], t: &mut f64, angle: &mut f64| {
            if duration > 0.0 {
                let p = Piece {
                    start: *t,
                    angle: *angle,
                    c,
                };
                *angle = p.angle(duration);
                *t += duration;
                pieces.push(p);
            }
        };
        // A change from w0 to w1 over `d` s.
        let change = |w0: f64, w1: f64, d: f64| match m.shape {
            MoveShape::Trapezoid => [w0, (w1 - w0) / d, 0.0, 0.0],
            MoveShape::SCurve => [
                w0,
                0.0,
                3.0 * (w1 - w0) / (d * d),
                -2.0 * (w1 - w0) / (d * d * d),
            ],
        };
        let strokes: &[f64] = if m.return_stroke {
            &[1.0, -1.0]
        } else {
            &[1.0]
        };
        for &sign in strokes {
            let w = sign * v;
            push(t_acc, change(0.0, w, t_acc), &mut t, &mut angle);
            push(cruise, [w, 0.0, 0.0, 0.0], &mut t, &mut angle);
            push(t_dec, change(w, 0.0, t_dec), &mut t, &mut angle);
            push(dwell, [0.0; 4], &mut t, &mut angle);
        }
        Ok(SpeedProfile {
            pieces,
            end: t,
            repeats: true,
            period_angle: angle,
        })
    }

    /// The piece at `t` and the time into it (a time past the end: the last piece, or for a
    /// repeating profile the same time of its period, with the periods' angle).
    fn locate(&self, t: f64) -> (&Piece, f64, f64) {
        let (t, turns) = if self.repeats && t >= self.end {
            let k = (t / self.end).floor();
            (t - k * self.end, k)
        } else {
            (t, 0.0)
        };
        let i = self
            .pieces
            .partition_point(|p| p.start <= t)
            .saturating_sub(1);
        let p = &self.pieces[i];
        (p, t - p.start, turns * self.period_angle)
    }

    /// The wave generator's angle `φw(t)`, rad, from 0 at `t = 0`.
    pub fn angle(&self, t: f64) -> f64 {
        let (p, tau, offset) = self.locate(t);
        let tau = if !self.repeats && t > self.end {
            // Holding the last speed: the last piece's end angle, then its end speed.
            let last = self.pieces.len() - 1;
            let d = self.end - self.pieces[last].start;
            return p.angle(d) + p.speed(d) * (t - self.end);
        } else {
            tau
        };
        offset + p.angle(tau)
    }

    /// The wave generator's angular acceleration `ω̇n(t)`, rad/s² (0 past the end of a profile
    /// that holds its last speed).
    pub fn acceleration(&self, t: f64) -> f64 {
        if !self.repeats && t > self.end {
            return 0.0;
        }
        let (p, tau, _) = self.locate(t);
        p.c[1] + tau * (2.0 * p.c[2] + 3.0 * tau * p.c[3])
    }

    /// The wave generator's speed `ωn(t)`, rad/s.
    pub fn speed(&self, t: f64) -> f64 {
        let (p, tau, _) = self.locate(t);
        if !self.repeats && t > self.end {
            return p.speed(self.end - p.start);
        }
        p.speed(tau)
    }

    /// The largest `|ωn|` of the profile, rad/s (sampled densely within each piece, exact at
    /// the pieces' ends, where linear pieces have their extremes).
    pub fn max_abs_speed(&self) -> f64 {
        let mut most: f64 = 0.0;
        for (i, p) in self.pieces.iter().enumerate() {
            let end = self.pieces.get(i + 1).map_or(self.end, |q| q.start);
            for k in 0..=16 {
                most = most.max(p.speed((end - p.start) * k as f64 / 16.0).abs());
            }
        }
        most
    }

    /// The first join of two pieces after `t` (s), where the speed's derivatives jump, or
    /// `f64::INFINITY` (a profile held after its end has none later).
    pub fn next_join_after(&self, t: f64) -> f64 {
        let (base, local) = if self.repeats {
            let k = (t / self.end).floor().max(0.0);
            (k * self.end, t - k * self.end)
        } else {
            (0.0, t)
        };
        if let Some(p) = self.pieces.iter().skip(1).find(|p| p.start > local) {
            return base + p.start;
        }
        if local < self.end {
            return base + self.end;
        }
        if self.repeats {
            base + self.end + self.pieces.get(1).map_or(self.end, |p| p.start)
        } else {
            f64::INFINITY
        }
    }

    /// The time the profile is defined up to, s (`f64::INFINITY` if it repeats).
    pub fn covers(&self) -> f64 {
        if self.repeats {
            f64::INFINITY
        } else {
            self.end
        }
    }

    /// Whether the speed is the same at every instant.
    pub fn is_constant(&self) -> bool {
        !self.repeats
            && self
                .pieces
                .iter()
                .all(|p| p.c[1..] == [0.0; 3] && p.c[0] == self.pieces[0].c[0])
    }
}

/// A quantity linear between `(time, value)` points from time 0, held after the last.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeTable {
    points: Vec<(f64, f64)>,
}

impl TimeTable {
    /// The table of `points`, which start at time 0 and rise strictly; the error says why not.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, String> {
        if points.len() < 2 {
            return Err(format!(
                "needs at least 2 points [time, value], has {}",
                points.len()
            ));
        }
        if points[0].0 != 0.0 {
            return Err(format!("must start at time 0, starts at {}", points[0].0));
        }
        for (i, &(t, v)) in points.iter().enumerate() {
            if !(t.is_finite() && v.is_finite()) {
                return Err(format!("point {i} [{t}, {v}] is not finite"));
            }
            if i > 0 && t <= points[i - 1].0 {
                return Err(format!(
                    "times must rise strictly: point {i} at {t} s follows {} s",
                    points[i - 1].0
                ));
            }
        }
        Ok(TimeTable {
            points: points.to_vec(),
        })
    }

    /// The first point after `t` (s), where the slope jumps, or `f64::INFINITY`.
    pub fn next_point_after(&self, t: f64) -> f64 {
        self.points
            .iter()
            .map(|p| p.0)
            .find(|&pt| pt > t)
            .unwrap_or(f64::INFINITY)
    }

    /// The value at time `t` (s).
    pub fn at(&self, t: f64) -> f64 {
        let i = self.points.partition_point(|p| p.0 <= t);
        if i >= self.points.len() {
            return self.points[self.points.len() - 1].1;
        }
        if i == 0 {
            return self.points[0].1;
        }
        let ((t0, v0), (t1, v1)) = (self.points[i - 1], self.points[i]);
        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The angle against a fine trapezoidal integration of the speed.
    fn check_angle_is_the_integral(p: &SpeedProfile, until: f64) {
        let n = 200_000;
        let dt = until / n as f64;
        let mut angle = 0.0;
        for k in 0..n {
            let t = k as f64 * dt;
            angle += 0.5 * dt * (p.speed(t) + p.speed(t + dt));
        }
        let scale = p.max_abs_speed() * until;
        assert!(
            (angle - p.angle(until)).abs() < 1e-8 * scale,
            "{angle} vs {}",
            p.angle(until)
        );
    }

    #[test]
    fn a_ramp_is_linear_in_speed_and_quadratic_in_angle() {
        let p = SpeedProfile::ramp(600.0, 3000.0, 10.0).unwrap();
        assert_eq!(p.speed(0.0), 600.0 * RPM);
        assert!((p.speed(5.0) - 1800.0 * RPM).abs() < 1e-12);
        // φ(10) = (600 + 3000)/2 rpm × 10 s = 300 revolutions.
        assert!((p.angle(10.0) - 300.0 * TAU).abs() < 1e-9);
        assert_eq!(p.covers(), 10.0);
        assert!((p.max_abs_speed() - 3000.0 * RPM).abs() < 1e-12);
        check_angle_is_the_integral(&p, 10.0);
        assert!(!p.is_constant());
        assert!(SpeedProfile::table(&[(0.0, 3000.0), (1.0, 3000.0)])
            .unwrap()
            .is_constant());
    }

    #[test]
    fn a_move_repeats_and_returns() {
        for shape in [MoveShape::Trapezoid, MoveShape::SCurve] {
            let m = Move {
                cruise_rpm: 3000.0,
                acceleration: 30_000.0,
                deceleration: Some(15_000.0),
                cruise: 0.5,
                dwell: 0.2,
                return_stroke: true,
                shape,
            };
            let p = SpeedProfile::point_to_point(&m).unwrap();
            // 0.1 s up, 0.5 s cruise, 0.2 s down, 0.2 s dwell: 1 s per stroke, 2 s per cycle.
            assert!((p.end - 2.0).abs() < 1e-12);
            assert_eq!(p.covers(), f64::INFINITY);
            assert!((p.speed(0.3) - 3000.0 * RPM).abs() < 1e-9);
            assert!((p.speed(1.3) + 3000.0 * RPM).abs() < 1e-9);
            assert_eq!(p.speed(0.9), 0.0);
            // The return stroke brings the joint back: the cycle's net angle is zero.
            assert!(p.period_angle.abs() < 1e-9, "{}", p.period_angle);
            assert!((p.angle(2.3) - p.angle(0.3)).abs() < 1e-9);
            // Stroke angle: (0.1/2 + 0.5 + 0.2/2) s at 50 rev/s = 32.5 revolutions.
            assert!(
                (p.angle(1.0) - 32.5 * TAU).abs() < 1e-9,
                "{}",
                p.angle(1.0) / TAU
            );
            check_angle_is_the_integral(&p, 4.5);
            // The joins: 0.1 (end of the acceleration), 0.6, 0.8, 1.0, 1.1, ..., then the next cycle.
            assert!((p.next_join_after(0.0) - 0.1).abs() < 1e-12);
            assert!((p.next_join_after(0.1) - 0.6).abs() < 1e-12);
            assert!((p.next_join_after(1.95) - 2.0).abs() < 1e-12);
            assert!((p.next_join_after(2.0) - 2.1).abs() < 1e-12);
            // Continuous speed at the pieces' joins.
            for k in 0..4000 {
                let t = k as f64 * 1e-3;
                assert!((p.speed(t + 1e-9) - p.speed(t)).abs() < 1e-3 * 3000.0 * RPM);
            }
        }
    }

    #[test]
    fn a_time_table_interpolates_and_holds() {
        let t = TimeTable::new(&[(0.0, 0.0), (2.0, 10.0), (3.0, -5.0)]).unwrap();
        assert_eq!(t.at(0.0), 0.0);
        assert_eq!(t.at(1.0), 5.0);
        assert_eq!(t.at(2.5), 2.5);
        assert_eq!(t.at(9.0), -5.0);
        assert!(TimeTable::new(&[(0.0, 1.0)])
            .unwrap_err()
            .contains("at least 2"));
    }

    #[test]
    fn bad_profiles_say_what_is_wrong() {
        let e = SpeedProfile::table(&[(0.0, 600.0), (0.0, 900.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("times must rise strictly"), "{e}");
        let e = SpeedProfile::table(&[(1.0, 600.0), (2.0, 900.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("must start at time 0"), "{e}");
        let e = SpeedProfile::ramp(600.0, f64::NAN, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("finite"), "{e}");
        let e = SpeedProfile::ramp(600.0, 900.0, 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("duration must be > 0"), "{e}");
    }
}
