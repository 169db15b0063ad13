use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::{Arc, Mutex};

/// A bar on stderr when it is a terminal, nothing when piped.
pub fn bar(total: u64, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {human_pos}/{human_len} ({per_sec}, eta {eta})",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// The library's progress callback drawn as a bar, one per stage; the bar is cleared when this
/// is dropped.
pub struct Bars {
    current: Arc<Mutex<Option<(String, ProgressBar)>>>,
}

impl Bars {
    pub fn new() -> Self {
        Bars {
            current: Arc::new(Mutex::new(None)),
        }
    }

    /// The callback to hand to the library.
    pub fn progress(&self) -> comply::Progress {
        let current = Arc::clone(&self.current);
        comply::Progress::new(move |what, done, total| {
            let Ok(mut slot) = current.lock() else {
                return;
            };
            if slot.as_ref().is_none_or(|(w, _)| w != what) {
                if let Some((_, old)) = slot.take() {
                    old.finish_and_clear();
                }
                *slot = Some((what.to_string(), bar(total, what)));
            }
            if let Some((_, b)) = slot.as_ref() {
                b.set_position(done);
            }
        })
    }
}

impl Drop for Bars {
    fn drop(&mut self) {
        if let Ok(mut slot) = self.current.lock()
            && let Some((_, b)) = slot.take()
        {
            b.finish_and_clear();
        }
    }
}
