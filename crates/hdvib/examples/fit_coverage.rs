//! The coverage of the fit's 95 % intervals over noise draws of the digital twin (issue 25):
//! for each of `DRAWS` sensor-noise seeds, the twin's records are fitted from the defaults, and
//! each parameter that is not reported as not identifiable counts whether its `interval_95`
//! holds the true value.
//!
//! ```sh
//! cargo run --release -p hdvib --example fit_coverage [DRAWS]
//! ```

#[path = "../tests/common/twin.rs"]
mod twin;

use hdvib::fit::result::Verdict;

fn main() {
    let draws: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let mut covered = [0u32; 5];
    let mut judged = [0u32; 5];
    let mut not_identifiable = [0u32; 5];
    let mut worst_error = [0.0f64; 5];
    let t = std::time::Instant::now();
    for seed in 1..=draws {
        let result = twin::fit(twin::ALL_FIVE, 2, 1e-9, seed);
        let mut row = Vec::new();
        for (i, (p, (_, _, truth))) in result.params.iter().zip(twin::TRUTH).enumerate() {
            if p.verdict == Verdict::NotIdentifiable {
                not_identifiable[i] += 1;
                row.push("n/i".to_string());
                continue;
            }
            judged[i] += 1;
            let [lo, hi] = p.interval_95.expect("a standard error");
            let inside = (lo..=hi).contains(&truth);
            covered[i] += u32::from(inside);
            let error = (p.value - truth) / truth;
            worst_error[i] = worst_error[i].max(error.abs());
            row.push(format!(
                "{:+.2}%{}",
                100.0 * error,
                if inside { "" } else { "!" }
            ));
        }
        println!(
            "seed {seed:2}: {}  (cost {:.1}, s² {:.3}, {} forward evaluations)",
            row.join("  "),
            result.cost,
            result.residual_variance,
            result.forward_evaluations
        );
    }
    println!("\n{draws} draws in {:.0} s", t.elapsed().as_secs_f64());
    for (i, (key, _, _)) in twin::TRUTH.iter().enumerate() {
        println!(
            "{key:34} covered {:2}/{:2}  not identifiable {:2}/{draws}  worst error {:.2} %",
            covered[i],
            judged[i],
            not_identifiable[i],
            100.0 * worst_error[i]
        );
    }
}
