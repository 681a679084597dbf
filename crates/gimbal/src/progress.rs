//! Progress bars for long runs: on stderr, only when stderr is a terminal (indicatif).

/// A progress bar on stderr if stderr is a terminal (and a label is given), else `None`.
pub(crate) fn bar(len: u64, label: Option<&str>) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    let label = label?;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    Some(bar)
}
