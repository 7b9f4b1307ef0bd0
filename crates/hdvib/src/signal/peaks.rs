//! Peak detection on an amplitude spectrum against a robust noise floor, and refinement of each
//! peak's frequency and amplitude between the grid points.

use super::{to_db, Spectrum};

/// How the noise floor under each grid point is estimated.
///
/// The floor is a *median* amplitude, robust to the lines themselves: as long as lines (with
/// their main lobes) cover less than half of the grid points it averages over, they do not lift
/// it. For pure noise the median of the amplitude spectrum is about 0.83 times its RMS level
/// (the median of a Rayleigh variable over its RMS), so "15 dB above the floor" is about 13.4 dB
/// above the RMS noise. The default is `Sliding { half_width: 32 }`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseFloor {
    /// One floor for the whole spectrum: the median of all its amplitudes. Right for a flat
    /// (white) noise floor.
    Global,
    /// The median of the `2 half_width + 1` grid points centred on each point (the run is slid
    /// inwards at the ends so it keeps its length; a spectrum shorter than it uses the global
    /// median). Follows a coloured floor. `half_width` counts grid points, not Hz.
    Sliding {
        /// Grid points each side of the centre. Default 32.
        half_width: usize,
    },
}

impl Default for NoiseFloor {
    fn default() -> Self {
        NoiseFloor::Sliding { half_width: 32 }
    }
}

/// How a peak's frequency and amplitude are estimated from the grid points around it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Refinement {
    /// None: the local maximum's grid frequency and amplitude (for flat-top, whose amplitude is
    /// within 0.113 % anyhow; the frequency is then only within half a grid step).
    None,
    /// Quadratic interpolation of the log amplitude through the maximum and its two neighbours
    /// (the Gaussian/"QIFFT" estimator): window-agnostic and cheap, but biased for every window
    /// here (for Hann up to 0.016 bin in frequency and +3.8 % in amplitude, measured in the
    /// `signal_peaks` tests).
    ParabolicLog,
    /// The default: fit the window's own spectrum. With `ρ` the larger neighbour over the maximum
    /// and `R` the window's exact response ([`crate::signal::Window::relative_response`]), the
    /// offset `d` of the line from the maximum solves `R(s - d) = ρ R(d)` (`s` the grid step in
    /// bins; bisection on `[0, s/2]`), then amplitude = maximum / `R(d)`. For Hann on DFT bins
    /// this is Grandke's ratio `d = (2ρ - 1)/(ρ + 1)`, for rectangular `d = ρ/(1 + ρ)`, but exact
    /// for finite `N`, any window and zoom grids. Exact for an isolated sinusoid up to the leakage
    /// of its negative-frequency image and of other lines. Falls back to `ParabolicLog` when the
    /// grid is coarser than the window's main lobe (`s` above its half-width).
    #[default]
    WindowKernel,
}

/// What [`find_peaks`] accepts as a peak and how it refines it.
///
/// A peak is a grid point (not the first or last) above its left neighbour and at least its
/// right one, that passes every test below; of two peaks closer than `min_separation_bins` only
/// the larger is kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakOptions {
    /// Noise-floor estimate. Default `NoiseFloor::Sliding { half_width: 32 }`.
    pub floor: NoiseFloor,
    /// Least height of the maximum above the noise floor at its index, dB (of amplitude,
    /// `20 log10`). Default 15 dB: a bin of Gaussian noise (Rayleigh amplitude) exceeds its
    /// median by 15 dB with probability 3e-10 (by 10 dB: 1e-3, a few false peaks per 4096 bins).
    pub min_above_floor_db: f64,
    /// Least topographic prominence, dB: the maximum over the higher of its two bases, a base
    /// being the lowest point between it and the nearest higher point on that side (or the end
    /// of the spectrum), as in `scipy.signal.peak_prominences` but as a ratio. Rejects the
    /// ripples that noise puts on the skirts of a strong line. Default 6 dB.
    pub min_prominence_db: f64,
    /// If set, the most a peak may be below the largest peak, dB. Default `Some(90.0)`: above
    /// the highest side lobes of Blackman-Harris and flat top (−92 dB, not monotone on the bins,
    /// so they would show as peaks over a low floor), and it drops arithmetic noise when the
    /// floor is (nearly) zero, as for synthetic pure tones. `None` for more dynamic range.
    pub max_below_largest_db: Option<f64>,
    /// Least distance between two peaks, in bins of the record (`sample_rate / N`); `None`
    /// (the default) means the window's main-lobe half-width
    /// ([`crate::signal::Window::main_lobe_half_width`]), so one line gives one peak.
    pub min_separation_bins: Option<f64>,
    /// Frequency and amplitude refinement. Default [`Refinement::WindowKernel`].
    pub refinement: Refinement,
}

impl Default for PeakOptions {
    fn default() -> Self {
        PeakOptions {
            floor: NoiseFloor::default(),
            min_above_floor_db: 15.0,
            min_prominence_db: 6.0,
            max_below_largest_db: Some(90.0),
            min_separation_bins: None,
            refinement: Refinement::default(),
        }
    }
}

/// One spectral peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Grid index of the local maximum in the spectrum.
    pub index: usize,
    /// Refined frequency of the line, Hz.
    pub frequency: f64,
    /// Refined peak amplitude of the line, in the signal's unit.
    pub amplitude: f64,
    /// Noise floor at `index`, in the signal's unit.
    pub floor: f64,
    /// Height of the local maximum above the floor, dB (`+inf` over a zero floor).
    pub above_floor_db: f64,
    /// Topographic prominence of the local maximum, dB (see [`PeakOptions::min_prominence_db`];
    /// `+inf` over a zero base).
    pub prominence_db: f64,
}

impl NoiseFloor {
    /// The half-width of the sliding window over a spectrum of `n` points, or `None` where the
    /// floor is the global median (`Global`, or a window not shorter than the spectrum).
    fn sliding_half_width(self, n: usize) -> Option<usize> {
        match self {
            NoiseFloor::Sliding { half_width } if 2 * half_width < n => Some(half_width),
            _ => None,
        }
    }
}

/// The noise floor under every grid point of `amplitude` (same length, same unit).
pub fn noise_floor(amplitude: &[f64], floor: NoiseFloor) -> Vec<f64> {
    let n = amplitude.len();
    match floor.sliding_half_width(n) {
        Some(half_width) => sliding_median(amplitude, half_width),
        None if n == 0 => Vec::new(),
        None => vec![median(&mut amplitude.to_vec()); n],
    }
}

/// The median of the `2 half_width + 1` values of `amplitude` centred on each index (the window
/// held inside the slice at its ends), for `2 half_width < amplitude.len()`.
///
/// The window is kept sorted (by `f64::total_cmp`) as it slides: one value leaves and one
/// enters per step, each placed by binary search, and the values between the two
/// places shift by one (a third of the window on average) rather than a selection over it. The
/// window's values are those a selection would see, so its middle one is the same number.
fn sliding_median(amplitude: &[f64], half_width: usize) -> Vec<f64> {
    let n = amplitude.len();
    let width = 2 * half_width + 1;
    // Each value as its key in `f64::total_cmp`'s order, an integer (the sign bit flips the
    // rest): the window is kept sorted by key, and a place in it is the count of keys below,
    // found by binary search on integers.
    let key = |v: f64| {
        let bits = v.to_bits() as i64;
        bits ^ ((((bits >> 63) as u64) >> 1) as i64)
    };
    let value = |k: i64| f64::from_bits((k ^ ((((k >> 63) as u64) >> 1) as i64)) as u64);
    let mut window: Vec<i64> = amplitude[..width].iter().map(|&v| key(v)).collect();
    window.sort_unstable();
    let below = |window: &[i64], k: i64| window.partition_point(|&w| w < k);
    let mut start = 0;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let wanted = i.saturating_sub(half_width).min(n - width);
        if wanted > start {
            let leaving = key(amplitude[start]);
            let entering = key(amplitude[start + width]);
            // The leaving value's first place, and the entering one's in the window as it
            // stands (leaving included).
            let out_at = below(&window, leaving);
            let into = below(&window, entering);
            if into <= out_at {
                // Those in [into, out) move up over the leaving value.
                window.copy_within(into..out_at, into + 1);
                window[into] = entering;
            } else {
                // Those in (out, into) move down over it; the entering value goes before `into`.
                window.copy_within(out_at + 1..into, out_at);
                window[into - 1] = entering;
            }
            start = wanted;
        }
        out.push(value(window[half_width]));
    }
    out
}

/// Median of a non-empty slice (the mean of the two middle values for an even length);
/// reorders it.
fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    let (_, upper, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let upper = *upper;
    if n % 2 == 1 {
        upper
    } else {
        let lower = v[..n / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + upper)
    }
}

/// The peaks of `spectrum` by `options` ([`PeakOptions`]), in increasing frequency.
///
/// The floor and the prominence are computed at the local maxima only, not at every grid
/// point: the floor as the median of the window [`noise_floor`] would take there (after a
/// count that rejects, without the median, a maximum the floor is sure to fail), the bases by
/// a walk over block maxima and minima. The numbers are those [`noise_floor`] and a scan to
/// the nearest higher point give.
pub fn find_peaks(spectrum: &Spectrum, options: &PeakOptions) -> Vec<Peak> {
    let a = &spectrum.amplitude;
    if a.len() < 3 {
        return Vec::new();
    }
    let mut floor = FloorAt::new(a, options.floor, options.min_above_floor_db);
    let bases = Bases::new(a);
    let mut candidates: Vec<(usize, f64, f64)> = (1..a.len() - 1)
        .filter(|&i| a[i] > a[i - 1] && a[i] >= a[i + 1])
        .filter_map(|i| floor.passing(i).map(|f| (i, f)))
        .map(|(i, f)| (i, f, to_db(a[i], bases.base(i))))
        .filter(|&(_, _, prominence)| prominence >= options.min_prominence_db)
        .collect();
    let largest = candidates.iter().map(|&(i, ..)| a[i]).fold(0.0, f64::max);
    if let Some(below) = options.max_below_largest_db {
        candidates.retain(|&(i, ..)| to_db(a[i], largest) >= -below);
    }
    // Strongest first; keep a peak unless a stronger kept one is too close.
    candidates.sort_by(|&(i, ..), &(j, ..)| a[j].total_cmp(&a[i]).then(i.cmp(&j)));
    let separation = options
        .min_separation_bins
        .unwrap_or_else(|| spectrum.window.main_lobe_half_width())
        / spectrum.step_in_bins();
    let mut kept: Vec<(usize, f64, f64)> = Vec::new();
    for candidate in candidates {
        let i = candidate.0;
        if kept
            .iter()
            .all(|&(j, ..)| (i as f64 - j as f64).abs() >= separation)
        {
            kept.push(candidate);
        }
    }
    kept.sort_unstable_by_key(|&(i, ..)| i);
    kept.into_iter()
        .map(|(index, floor, prominence_db)| {
            let (frequency, amplitude) = refine_peak(spectrum, index, options.refinement);
            Peak {
                index,
                frequency,
                amplitude,
                floor,
                above_floor_db: to_db(a[index], floor),
                prominence_db,
            }
        })
        .collect()
}

/// The noise floor of [`noise_floor`] at single grid points of `a`, and the test of a point
/// against it.
struct FloorAt<'a> {
    a: &'a [f64],
    /// Least height above the floor, dB.
    db: f64,
    /// `10^(-db/20) (1 + 1e-9)` when `|db| <= 1000`: a point passes only if at least
    /// `half_width + 1` values of its window are at or below it times this.
    scale: Option<f64>,
    /// The global median, when the floor is one for the whole spectrum.
    global: Option<f64>,
    /// Half-width of the sliding window (when `global` is `None`).
    half_width: usize,
    /// The window's values, reordered by the selection.
    scratch: Vec<f64>,
}

impl<'a> FloorAt<'a> {
    fn new(a: &'a [f64], floor: NoiseFloor, db: f64) -> Self {
        let (global, half_width) = match floor.sliding_half_width(a.len()) {
            Some(half_width) => (None, half_width),
            None => (Some(median(&mut a.to_vec())), 0),
        };
        FloorAt {
            a,
            db,
            scale: (db.abs() <= 1000.0).then(|| 10f64.powf(-db / 20.0) * (1.0 + 1e-9)),
            global,
            half_width,
            scratch: Vec::with_capacity(2 * half_width + 1),
        }
    }

    /// The floor at `i` if `a[i]` stands at least `db` above it (`to_db(a[i], floor) >= db`).
    fn passing(&mut self, i: usize) -> Option<f64> {
        let floor = match self.global {
            Some(floor) => floor,
            None => {
                let (n, h) = (self.a.len(), self.half_width);
                let width = 2 * h + 1;
                let start = i.saturating_sub(h).min(n - width);
                let window = &self.a[start..start + width];
                // The median is the (h + 1)-th smallest: with h + 1 values or more above `t`
                // (a NaN is not above), it is above `t` too (or a NaN, which no point passes),
                // and `a[i]` is more than 8e-9 dB short of `db` above it (the margin covers the
                // rounding of `t` and of `to_db`, for |db| <= 1000).
                if let Some(t) = self.scale.map(|scale| self.a[i] * scale) {
                    if t.is_finite() && window.iter().filter(|&&v| v > t).count() > h {
                        return None;
                    }
                }
                self.scratch.clear();
                self.scratch.extend_from_slice(window);
                *self.scratch.select_nth_unstable_by(h, f64::total_cmp).1
            }
        };
        (to_db(self.a[i], floor) >= self.db).then_some(floor)
    }
}

/// Points per block of [`Bases`]' levels.
const BLOCK: usize = 64;

/// The bases of the maxima of a spectrum `a` (see [`PeakOptions::min_prominence_db`]). On each
/// side of a maximum the walk looks for the nearest strictly higher point, keeping the lowest
/// value it passes; it skips whole blocks of points whose maximum is not higher, on levels of
/// blocks of 64, 64², … points. A base costs a few hundred steps, however far the higher point
/// is (a strong line's runs to the ends of the spectrum), and the levels take `2n/63` values.
struct Bases<'a> {
    a: &'a [f64],
    /// `levels[k]`: the (maximum, minimum) of each block of `BLOCK^(k+1)` points, the last
    /// block of a level possibly shorter; the last level has at most `BLOCK` blocks.
    levels: Vec<Vec<(f64, f64)>>,
}

impl<'a> Bases<'a> {
    fn new(a: &'a [f64]) -> Self {
        let mut levels: Vec<Vec<(f64, f64)>> = Vec::new();
        if a.len() > BLOCK {
            levels.push(
                a.chunks(BLOCK)
                    .map(|c| {
                        c.iter()
                            .fold((f64::NEG_INFINITY, f64::INFINITY), |(hi, lo), &v| {
                                (hi.max(v), lo.min(v))
                            })
                    })
                    .collect(),
            );
        }
        while let Some(last) = levels.last().filter(|l| l.len() > BLOCK) {
            let next = last
                .chunks(BLOCK)
                .map(|c| {
                    c.iter()
                        .fold((f64::NEG_INFINITY, f64::INFINITY), |(hi, lo), &(h, l)| {
                            (hi.max(h), lo.min(l))
                        })
                })
                .collect();
            levels.push(next);
        }
        Bases { a, levels }
    }

    /// Entries on level `k` (0: the points).
    fn len(&self, k: usize) -> usize {
        match k {
            0 => self.a.len(),
            _ => self.levels[k - 1].len(),
        }
    }

    /// The (maximum, minimum) of entry `p` of level `k`.
    fn entry(&self, k: usize, p: usize) -> (f64, f64) {
        match k {
            0 => (self.a[p], self.a[p]),
            _ => self.levels[k - 1][p],
        }
    }

    /// The higher of the two bases of the maximum at `i`: on each side, the lowest value
    /// between `i` and the nearest strictly higher point (or the end), `a[i]` included.
    fn base(&self, i: usize) -> f64 {
        self.walk(i, Side::Left).max(self.walk(i, Side::Right))
    }

    /// The lowest value from `a[i]` to the nearest point beyond it on `side` higher than
    /// `a[i]` (that point excluded), or to the end.
    fn walk(&self, i: usize, side: Side) -> f64 {
        let t = self.a[i];
        let mut lowest = t;
        let top = self.levels.len();
        let (mut k, mut p) = match side {
            Side::Left if i == 0 => return lowest,
            Side::Left => (0, i - 1),
            Side::Right if i + 1 == self.a.len() => return lowest,
            Side::Right => (0, i + 1),
        };
        // Invariant: entry `p` of level `k` is the next one to look at, and every point
        // between `i` and it has been taken into `lowest`.
        loop {
            // An entry that starts a block on its side stands for that whole block: look at
            // the block on the level above instead.
            let starts_block = match side {
                Side::Left => p % BLOCK == BLOCK - 1,
                Side::Right => p % BLOCK == 0,
            };
            if k < top && starts_block {
                p /= BLOCK;
                k += 1;
                continue;
            }
            let (high, low) = self.entry(k, p);
            if high > t {
                return self.descend(k, p, t, lowest, side);
            }
            lowest = lowest.min(low);
            match side {
                Side::Left if p == 0 => return lowest,
                Side::Left => p -= 1,
                Side::Right if p + 1 == self.len(k) => return lowest,
                Side::Right => p += 1,
            }
        }
    }

    /// From entry `p` of level `k`, which holds a point higher than `t`, down to the first such
    /// point on the walk's side, taking the points before it into `lowest`.
    fn descend(&self, mut k: usize, mut p: usize, t: f64, mut lowest: f64, side: Side) -> f64 {
        while k > 0 {
            k -= 1;
            p = match side {
                Side::Left => ((p + 1) * BLOCK).min(self.len(k)) - 1,
                Side::Right => p * BLOCK,
            };
            loop {
                let (high, low) = self.entry(k, p);
                if high > t {
                    break;
                }
                lowest = lowest.min(low);
                match side {
                    Side::Left => p -= 1,
                    Side::Right => p += 1,
                }
            }
        }
        lowest
    }
}

/// The direction of a walk from a maximum.
#[derive(Clone, Copy)]
enum Side {
    Left,
    Right,
}

/// The refined `(frequency Hz, amplitude)` of the line whose local maximum is at grid `index`
/// of `spectrum` (see [`Refinement`]). `index` must have a neighbour on each side; the first and
/// last grid points are returned unrefined.
pub fn refine_peak(spectrum: &Spectrum, index: usize, refinement: Refinement) -> (f64, f64) {
    let a = &spectrum.amplitude;
    let unrefined = (spectrum.frequency(index), a[index]);
    if index == 0 || index + 1 >= a.len() || a[index] <= 0.0 {
        return unrefined;
    }
    let (left, centre, right) = (a[index - 1], a[index], a[index + 1]);
    let step = spectrum.step_in_bins();
    let window = spectrum.window;
    let method = match refinement {
        Refinement::WindowKernel if step > window.main_lobe_half_width() => {
            Refinement::ParabolicLog
        }
        other => other,
    };
    match method {
        Refinement::None => unrefined,
        Refinement::ParabolicLog => {
            let (l, c, r) = (left.ln(), centre.ln(), right.ln());
            let p = 0.5 * (l - r) / (l - 2.0 * c + r);
            if !p.is_finite() {
                return unrefined;
            }
            let p = p.clamp(-0.5, 0.5);
            (
                spectrum.frequency(index) + p * spectrum.frequency_step,
                (c - 0.25 * (l - r) * p).exp(),
            )
        }
        Refinement::WindowKernel => {
            let n = spectrum.record_length;
            let response = |d: f64| window.relative_response(n, d);
            let (sign, rho) = if right >= left {
                (1.0, right / centre)
            } else {
                (-1.0, left / centre)
            };
            // g(d) = R(s - d) - ρ R(d): g(0) ≤ 0 ≤ g(s/2) when R(s) ≤ ρ ≤ 1.
            let g = |d: f64| response(step - d) - rho * response(d);
            let (mut lo, mut hi) = (0.0, 0.5 * step);
            if g(lo) >= 0.0 {
                hi = 0.0;
            } else {
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if g(mid) < 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo <= 1e-15 * step {
                        break;
                    }
                }
            }
            let d = 0.5 * (lo + hi);
            (
                spectrum.frequency(index) + sign * d * spectrum.bin_width(),
                centre / response(d),
            )
        }
    }
}

/// The standard deviation, Hz, of a refined peak's frequency that the noise under it causes, per
/// unit of its floor-to-amplitude ratio: `σ_f = frequency_sigma_factor(s) · floor / amplitude`
/// (docs/model.md §9.16).
///
/// A sinusoid of amplitude `A` in white noise of standard deviation `σ` per sample, analysed
/// with window `w` over `N` samples (times `t_k` from the window's centre), puts the maximum of
/// the windowed spectrum at an error of standard deviation
/// `σ_ω = √2 σ √(Σ w_k² t_k²) / (A Σ w_k t_k²)` rad/sample (the Cramér–Rao bound
/// `√(24 σ² / (A² N³))` for the rectangular window); the median of the amplitude spectrum of
/// such noise (the floor of [`find_peaks`]) is `2 σ √(ln 2 Σ w²) / Σ w`. This is their product
/// over `floor`, `σ_ω / (2π) · sample_rate` per `σ`, times the refinement's efficiency penalty
/// ([`refinement_penalty`]): the three-bin refinement of [`find_peaks`] spreads more than the
/// maximum of the windowed spectrum when a line is near a bin. 0 for a spectrum of fewer than 2
/// samples.
pub fn frequency_sigma_factor(spectrum: &Spectrum) -> f64 {
    let n = spectrum.record_length;
    if n < 2 {
        return 0.0;
    }
    let w = spectrum.window.coefficients(n);
    let sum: f64 = w.iter().sum();
    let centre = w.iter().enumerate().map(|(k, v)| k as f64 * v).sum::<f64>() / sum;
    let (mut sum_sq, mut sum_sq_t2, mut sum_t2) = (0.0, 0.0, 0.0);
    for (k, v) in w.iter().enumerate() {
        let t2 = (k as f64 - centre).powi(2);
        sum_sq += v * v;
        sum_sq_t2 += v * v * t2;
        sum_t2 += v * t2;
    }
    // σ per unit floor, then σ_ω per unit σ and amplitude.
    let sigma_per_floor = sum / (2.0 * (std::f64::consts::LN_2 * sum_sq).sqrt());
    let omega_per_sigma = std::f64::consts::SQRT_2 * sum_sq_t2.sqrt() / sum_t2;
    // Flat top's main lobe is flat by design (Σ w t² < 0): its magnitude is used, which
    // overstates the spread (docs/model.md §9.16).
    refinement_penalty(spectrum.window)
        * sigma_per_floor
        * omega_per_sigma.abs()
        * spectrum.sample_rate
        / std::f64::consts::TAU
}

/// How much more the refined frequency of [`find_peaks`] ([`Refinement::WindowKernel`]) spreads
/// than the maximum of the windowed spectrum, at worst over the line's offset from the bins:
/// the largest ratio measured by Monte Carlo (`tests/peak_uncertainty.rs`, 400 draws at
/// offsets 0, 0.1, 0.25, 0.4, 0.5 bin), rounded up: a line on a bin is refined from neighbours
/// that hold little of it (for the rectangular window, none).
pub fn refinement_penalty(window: super::Window) -> f64 {
    use super::Window;
    match window {
        Window::Rectangular => 7.5,
        Window::Hann => 1.4,
        Window::Hamming => 1.6,
        Window::BlackmanHarris => 1.3,
        Window::FlatTop => 1.0,
    }
}

/// How much wider than one line a peak must be to be flagged as holding several
/// ([`wider_than_one_line`]): 1.1 times.
pub const MERGED_WIDTH_RATIO: f64 = 1.1;

/// The full width, in bins of the record, at which the peak `p` of `spectrum` falls to half its
/// refined amplitude (−6 dB) on both sides, the crossing interpolated linearly between grid
/// points; `None` if a side reaches the end of the spectrum first or the half-amplitude level is
/// within twice the floor.
pub fn peak_width_bins(spectrum: &Spectrum, p: &Peak) -> Option<f64> {
    let a = &spectrum.amplitude;
    let readable = 0.5 * p.amplitude > 2.0 * p.floor;
    if !readable || p.index >= a.len() {
        return None;
    }
    half_width_on_grid(a.len(), p.index, 0.5 * p.amplitude, |j| a[j])
        .map(|w| w * spectrum.step_in_bins())
}

/// The grid distance, in grid steps, between the two crossings of `half` on each side of
/// `index` by `value` over `0..len`, interpolated linearly.
fn half_width_on_grid(
    len: usize,
    index: usize,
    half: f64,
    value: impl Fn(usize) -> f64,
) -> Option<f64> {
    let crossing = |step: isize| -> Option<f64> {
        let mut j = index as isize;
        loop {
            let next = j + step;
            if next < 0 || next as usize >= len {
                return None;
            }
            let (hi, lo) = (value(j as usize), value(next as usize));
            if lo < half {
                let t = (hi - half) / (hi - lo);
                return Some((j as f64 + step as f64 * t - index as f64).abs());
            }
            j = next;
        }
    };
    Some(crossing(-1)? + crossing(1)?)
}

/// The width [`peak_width_bins`] reads for one line of `spectrum`'s window at the refined
/// frequency and amplitude of `p`, on the same grid: the window's exact response
/// ([`crate::signal::Window::relative_response`]) sampled where the grid samples the line.
pub fn line_width_bins(spectrum: &Spectrum, p: &Peak) -> Option<f64> {
    let (n, bin) = (spectrum.record_length, spectrum.bin_width());
    let model = |j: usize| {
        p.amplitude
            * spectrum
                .window
                .relative_response(n, (spectrum.frequency(j) - p.frequency) / bin)
    };
    half_width_on_grid(spectrum.len(), p.index, 0.5 * p.amplitude, model)
        .map(|w| w * spectrum.step_in_bins())
}

/// Whether the peak `p` of `spectrum` is wider at half amplitude than [`MERGED_WIDTH_RATIO`]
/// times one line of its window at the same place on the grid ([`peak_width_bins`],
/// [`line_width_bins`]): a peak of lines the record does not resolve (e.g. 99.505 and 100 Hz
/// on 2.02 s, read as one at 99.73 Hz, 2.34 bins wide where one line is 2.0). `false` where the
/// width cannot be read.
pub fn wider_than_one_line(spectrum: &Spectrum, p: &Peak) -> bool {
    match (peak_width_bins(spectrum, p), line_width_bins(spectrum, p)) {
        (Some(w), Some(one)) => w > MERGED_WIDTH_RATIO * one,
        _ => false,
    }
}
