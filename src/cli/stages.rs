//! Timed stages with a spinner on the terminal (hidden when stderr is not one).

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Runs `f` as the stage `name`, recording its time in `times`.
pub fn stage<T>(times: &mut Vec<(&'static str, Duration)>, name: &'static str, f: impl FnOnce() -> T) -> T {
    let bar = ProgressBar::new_spinner().with_message(name);
    bar.set_style(ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("valid template"));
    bar.enable_steady_tick(Duration::from_millis(120));
    let start = Instant::now();
    let out = f();
    bar.finish_and_clear();
    times.push((name, start.elapsed()));
    out
}

/// "load 3 ms | tiling 25 ms | ..."
pub fn format_times(times: &[(&'static str, Duration)]) -> String {
    times.iter().map(|(n, d)| format!("{n} {:.0} ms", d.as_secs_f64() * 1e3)).collect::<Vec<_>>().join(" | ")
}
