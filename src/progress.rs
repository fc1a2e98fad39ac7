//! Progress display for long runs (a bar on stderr, hidden when stderr is not a terminal).

/// A progress bar on stderr (hidden when stderr is not a terminal): `what [=====>   ] done/total`.
pub fn progress_bar(total: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}
