//! Progress bars on standard error, driven by [`shape_terra::Progress`].
//!
//! A stage gets a bar only once it has run for a second, so quick stages leave no trace. A
//! watcher thread looks at the current stage ten times a second, which also covers stages that
//! report rarely (the bar's clock keeps moving). Bars are off with `--quiet` and whenever
//! standard error is not a terminal (then nothing is spawned at all; indicatif's stderr target
//! would hide them too).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Run time after which a stage shows a bar.
const SHOW_AFTER: Duration = Duration::from_secs(1);
/// Resolution of a bar (positions per stage).
const STEPS: u64 = 1000;

struct State {
    stage: String,
    started: Instant,
    fraction: f64,
    done: bool,
}

/// The progress display of one command.
pub struct Bars {
    shared: Option<Arc<(Mutex<State>, Condvar)>>,
    watcher: Option<JoinHandle<()>>,
}

impl Bars {
    /// Bars on standard error, or none at all when `quiet` or when it is not a terminal.
    pub fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Self {
                shared: None,
                watcher: None,
            };
        }
        let shared = Arc::new((
            Mutex::new(State {
                stage: String::new(),
                started: Instant::now(),
                fraction: 0.0,
                done: false,
            }),
            Condvar::new(),
        ));
        let theirs = Arc::clone(&shared);
        let watcher = std::thread::Builder::new()
            .name("progress".into())
            .spawn(move || watch(&theirs))
            .ok();
        Self {
            shared: watcher.as_ref().map(|_| shared),
            watcher,
        }
    }

    /// Enters `stage` (or moves within it) at `fraction` in [0, 1]. Never cancels.
    pub fn set(&mut self, stage: &str, fraction: f64) -> bool {
        if let Some(shared) = &self.shared {
            let mut s = shared.0.lock().unwrap_or_else(|e| e.into_inner());
            if s.stage != stage {
                s.stage = stage.to_string();
                s.started = Instant::now();
            }
            s.fraction = if fraction.is_finite() {
                fraction.clamp(0.0, 1.0)
            } else {
                0.0
            };
        }
        true
    }

    /// Ends the current stage (its bar, if shown, is completed and kept on screen).
    pub fn finish(&mut self) {
        self.set("", 0.0);
    }
}

impl shape_terra::Progress for Bars {
    fn update(&mut self, stage: &str, fraction: f64) -> bool {
        self.set(stage, fraction)
    }
}

impl Drop for Bars {
    fn drop(&mut self) {
        if let Some(shared) = self.shared.take() {
            shared.0.lock().unwrap_or_else(|e| e.into_inner()).done = true;
            shared.1.notify_all();
        }
        if let Some(w) = self.watcher.take() {
            let _ = w.join();
        }
    }
}

fn new_bar(stage: &str, elapsed: Duration) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(STEPS), ProgressDrawTarget::stderr())
        .with_elapsed(elapsed);
    let style = ProgressStyle::with_template("{prefix:>10} [{bar:40}] {percent:>3}% {elapsed}")
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_prefix(stage.to_string());
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

fn watch(shared: &(Mutex<State>, Condvar)) {
    let mut shown: Option<(String, ProgressBar)> = None;
    let mut s = shared.0.lock().unwrap_or_else(|e| e.into_inner());
    loop {
        if shown.as_ref().is_some_and(|(stage, _)| *stage != s.stage) || s.done {
            if let Some((_, bar)) = shown.take() {
                bar.set_position(STEPS);
                bar.finish();
            }
        }
        if s.done {
            return;
        }
        if shown.is_none() && !s.stage.is_empty() && s.started.elapsed() >= SHOW_AFTER {
            shown = Some((s.stage.clone(), new_bar(&s.stage, s.started.elapsed())));
        }
        if let Some((_, bar)) = &shown {
            bar.set_position((s.fraction * STEPS as f64) as u64);
        }
        s = shared
            .1
            .wait_timeout(s, Duration::from_millis(100))
            .unwrap_or_else(|e| e.into_inner())
            .0;
    }
}
