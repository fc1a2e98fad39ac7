//! Progress display for long runs (a bar on stderr, hidden when stderr is not a terminal).

/// The bar's layout: message, bar, done/total, percent, time left.
pub const PROGRESS_TEMPLATE: &str = "{msg} [{bar:40}] {pos}/{len} {percent}% (ETA {eta})";

/// A progress bar on stderr (hidden when stderr is not a terminal):
/// `what [=====>   ] done/total 42% (ETA 3s)`, the estimated time left from the rate so far.
pub fn progress_bar(total: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(PROGRESS_TEMPLATE) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}
