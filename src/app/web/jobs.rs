//! Jobs: opening a session (URL, drop, picker), re-summarizing, cancelling, and what
//! the worker sends back; a new session replaces the one on screen only when ready.

use super::*;
use arrival::Prepared;

impl ThreeFlowApp {
    pub(super) fn load_url(&mut self, url: String, ctx: &egui::Context) {
        self.start_job(State::Loading, format!("downloading {url}"));
        // The session's full address, for links and embed code.
        let absolute = window()
            .location()
            .href()
            .ok()
            .and_then(|base| web_sys::Url::new_with_base(&url, &base).ok())
            .map(|u| u.href())
            .unwrap_or_else(|| url.clone());
        self.opening.1 = Some(absolute);
        self.load_token += 1;
        let token = self.load_token;
        let inbox = self.inbox.clone();
        let ctx = ctx.clone();
        let every = self.progress_every.clone();
        // Cancel (or a newer load) stops the download itself, not just its result.
        self.abort = web_sys::AbortController::new().ok();
        let signal = self.abort.as_ref().map(|a| a.signal());
        wasm_bindgen_futures::spawn_local(async move {
            let msg = match download(&url, signal, &inbox, &ctx, every).await {
                Ok(blob) => {
                    let name = url
                        .rsplit('/')
                        .next()
                        .unwrap_or("session.zip")
                        .split('?')
                        .next()
                        .unwrap_or("session.zip")
                        .to_string();
                    Msg::Downloaded(token, Ok((name, blob)))
                }
                Err(e) => Msg::Downloaded(token, Err(e)),
            };
            inbox.borrow_mut().push_back(msg);
            ctx.repaint_once();
        });
    }

    /// Opens files the frame was handed (a picker or a drop whose open was not posted
    /// at once: [`OpenNow`]).
    pub(super) fn open(&mut self, name: String, files: Vec<(String, web_sys::Blob)>) {
        if self.link.is_none() {
            return self.set_error("the summarizing worker is not running; reload the page".into());
        }
        let (msg, blobs) = self.open_ask().message(&name, &files);
        if let Some(link) = &mut self.link {
            link.send_blobs(&msg, &blobs);
        }
        self.opened(name);
    }

    /// The page's side of an open whose message has gone to the worker: its job. The
    /// previous session stays on screen (and comes back on cancel) until the new one's
    /// summary arrives.
    pub(super) fn opened(&mut self, name: String) {
        self.start_job(State::Loading, format!("reading {name}"));
        // A session still being decoded from an earlier open is not wanted any more.
        self.forget_decoding();
        self.opening.0 = name;
    }

    /// What an open asks of the worker, as the page stands now.
    fn open_ask(&self) -> OpenAsk {
        // The step the page will show first, unless the address names another: the
        // display a link in the address will set, else the one on screen.
        let first = match &self.link_pending {
            Some(l) if l.select.is_some() => None,
            l => {
                let display = l.as_ref().map_or(self.display, |l| l.display);
                self.worker_steps.first_step(display, self.simplify_kept())
            }
        };
        OpenAsk {
            weights: self.weights.values.0,
            cost: Some(self.cost.name().to_string()),
            first,
        }
    }

    /// The open that the file picker, or a drop, posts itself once its files are
    /// there; `None` while the worker is not ready (the next frame opens them).
    pub(super) fn open_now(&self) -> Option<OpenNow> {
        let link = self.link.as_ref().filter(|l| l.ready)?;
        Some(OpenNow {
            ask: self.open_ask(),
            worker: link.worker.clone(),
            mine: link.epoch.get(),
            epoch: link.epoch.clone(),
        })
    }

    pub(super) fn resummarize(&mut self) {
        if !self.has_summary() || self.link.is_none() {
            return;
        }
        self.moment = self
            .loaded
            .as_mut()
            .and_then(|l| l.summary.as_mut())
            .map(|s| s.view.moment(&s.levels));
        let weights = self.weights.values.0;
        let cost = Some(self.cost.name().to_string());
        if let Some(link) = &mut self.link {
            link.send(&ToWorker::Summarize { weights, cost }, &[]);
        }
        self.start_job(State::Summarizing, "summarizing".into());
    }

    /// The settings show these weights and cost (those a summary was made with).
    fn settings_of(&mut self, (weights, cost): (crate::flow::Weights, crate::flow::CostKind)) {
        if weights != self.weights.values {
            self.weights = crate::app::weights::WeightFields::new(weights);
        }
        self.cost = cost;
    }

    pub(super) fn cancel(&mut self) {
        // The encoding of the session on screen, if it came and was not read yet, before
        // the worker that sent it goes (the fresh one is handed it).
        self.keep_waiting_pieces();
        self.load_token += 1; // a download still running is dropped when it ends
        if let Some(a) = self.abort.take() {
            a.abort();
        }
        self.incoming = None;
        self.forget_decoding();
        self.arrived = None;
        self.halves.summary_taken();
        if let Some(link) = &mut self.link {
            // A highlight or a measure asked of the old worker never comes.
            self.marks.forget_asked();
            self.worker_quality.forget_asked();
            if let Err(e) = link.restart() {
                return self.set_error(e);
            }
            self.spares = 0; // they went with the old worker
            self.worker_steps.forget_asked();
            // The new worker has no session: hand it the one the page shows and its
            // summary, so that re-summarizing, and drawing its steps, still work.
            if let Some(l) = self.loaded.as_ref() {
                if let Some(s) = &l.summary {
                    let summary = Some((s.json.clone(), s.number));
                    match &l.session {
                        Some(session) => link.send(
                            &ToWorker::Adopt { pieces: 1, summary },
                            &[&session_bin::encode(session)],
                        ),
                        None => link.send_kept(
                            &ToWorker::Adopt {
                                pieces: l.pieces.len(),
                                summary,
                            },
                            &l.pieces,
                        ),
                    }
                }
            }
        }
        // A cancel goes back to the summary on screen, if any, and to the weights and
        // cost it was made with (the settings, the status and a link then say what the
        // view shows); else the page is idle.
        self.resummarize_pending = false;
        let made_with = self.loaded.as_ref().and_then(|l| l.summary.as_ref());
        if let Some(made_with) = made_with.map(|s| s.made_with) {
            self.settings_of(made_with);
        }
        self.state = if self.has_summary() {
            State::Ready
        } else {
            self.loaded = None;
            State::Idle
        };
        self.moment = None;
        self.phase = "cancelled".into();
    }

    pub(super) fn handle(&mut self, msg: Msg, ctx: &egui::Context) {
        match msg {
            Msg::Worker(ToPage::Ready, _) => {
                if let Some(l) = &mut self.link {
                    l.on_ready();
                }
            }
            Msg::Download(done, total) => {
                if self.state == State::Loading {
                    self.progress = total.map_or(0.0, |t| if t > 0.0 { done / t } else { 0.0 });
                }
            }
            Msg::Worker(
                ToPage::Progress {
                    phase,
                    done,
                    total,
                    memory,
                },
                _,
            ) => {
                self.worker_memory = memory;
                let phase = crate::flow::Phase::from(phase);
                let label = phase.label();
                let state = if phase == crate::flow::Phase::Reading {
                    State::Loading
                } else {
                    State::Summarizing
                };
                let starts = label != self.phase || state != self.state;
                if label != self.phase {
                    self.phase = label.to_string();
                    self.phase_started = now_ms();
                }
                self.state = state;
                self.progress = if total > 0 {
                    done as f64 / total as f64
                } else {
                    0.0
                };
                // Each phase is announced as it starts, even one shorter than a frame;
                // the frame publishes the figures of the last progress it handled.
                if starts {
                    self.publish_status();
                }
            }
            Msg::Worker(ToPage::Session { info }, pieces) => self.on_session(info, pieces, ctx),
            Msg::Worker(ToPage::Pieces { .. }, pieces) => self.on_pieces(pieces),
            Msg::Decoded(token, loaded) => self.on_decoded(token, loaded),
            Msg::Indexed(token, index) => self.on_indexed(token, *index, ctx),
            Msg::Fetched(token, fetched) => self.on_fetched(token, fetched),
            Msg::Worker(ToPage::Drawn { info }, buffers) => self.on_drawn(info, &buffers),
            Msg::Worker(
                ToPage::Summary {
                    json,
                    number,
                    seconds,
                    memory,
                    first,
                },
                buffers,
            ) => {
                if let Some(first) = first {
                    self.worker_steps.came_with_summary(*first, &buffers);
                }
                self.worker_memory = memory;
                self.arrived = Some((json, seconds, number));
                self.state = State::Summarizing;
                self.phase = "building the levels of detail".into();
                self.phase_started = now_ms();
                self.progress = 0.0;
                self.publish_status();
            }
            Msg::Worker(ToPage::Bundle { name }, buffers) => {
                let saved = match buffers.first() {
                    Some(b) => save_bytes(&name, &b.to_vec(), "application/octet-stream"),
                    None => Err("the worker sent no bundle; try again".into()),
                };
                self.report(saved);
            }
            Msg::Worker(ToPage::GifProgress { frames }, _) => self.on_gif_progress(frames),
            Msg::Worker(ToPage::Spares { helpers }, _) => self.spares = helpers,
            Msg::Worker(
                ToPage::Gif {
                    name,
                    frames,
                    width,
                    height,
                },
                buffers,
            ) => self.on_gif(
                name,
                buffers.first().map(|b| b.to_vec()).as_deref(),
                (width, height, frames),
            ),
            Msg::Worker(
                ToPage::Marks {
                    token,
                    node,
                    error,
                    seconds,
                },
                buffers,
            ) => self.on_marks(
                (token, node),
                error,
                seconds,
                buffers.first().map(|b| b.to_vec()).as_deref(),
            ),
            Msg::Worker(
                ToPage::Quality {
                    token,
                    k,
                    quality,
                    error,
                    ..
                },
                _,
            ) => self.on_quality((token, k), quality, error),
            Msg::Worker(ToPage::Error { message }, _) => {
                // The GIF the worker was making, if any, is lost with it.
                self.end_clip();
                self.set_error(message)
            }
            Msg::Error(e) => self.set_error(e),
            Msg::Open(name, files) => {
                // Dropped or picked: no address to link to.
                self.opening.1 = None;
                self.open(name, files)
            }
            Msg::Opened(name) => {
                self.opening.1 = None;
                self.opened(name)
            }
            // Handled by the frame loop (it needs the context).
            Msg::Address(_) => {}
            // A cancelled (or superseded) download's end, or failure, is not news.
            Msg::Downloaded(token, _) if token != self.load_token => {}
            Msg::Downloaded(_, Ok((name, blob))) => self.open(name.clone(), vec![(name, blob)]),
            Msg::Downloaded(_, Err(e)) => self.set_error(e),
            Msg::Notice(text) => self.notice = Some((text, now_ms())),
        }
    }

    /// Turns the summary that arrived into levels, and shows it: a new session replaces
    /// the one on screen only now.
    pub(super) fn finish_summary(
        &mut self,
        prepared: Prepared,
        index: Option<ReplayIndex>,
        ctx: &egui::Context,
    ) {
        let Prepared {
            json,
            seconds,
            number,
            levels,
            weights,
            cost,
        } = prepared;
        self.worker_seconds = Some(seconds);
        let fresh = self.incoming.is_some();
        let keep_simplify = self.simplify_kept();
        let Some(loaded) = self.incoming.as_mut().or(self.loaded.as_mut()) else {
            return;
        };
        self.marks.new_summary();
        let mut view = ViewState::new(&levels, keep_simplify);
        view.set_filter(loaded.filter.touched());
        // A re-summarize keeps the level and the moment on screen.
        if let Some(m) = self.moment.take().filter(|_| !fresh) {
            view.go_to(&levels, m);
        }
        loaded.summary = Some(ViewSummary {
            levels,
            json,
            number,
            made_with: (weights, cost),
            index,
            view,
            steps: StepCache::new(),
            quality: Default::default(),
        });
        if fresh {
            self.loaded = self.incoming.take();
            self.worker_steps.new_session();
            self.frame_pending = true;
            self.camera = OrbitCamera::default();
            self.session_url = self.opening.1.take();
            // The settings show what the summary was made with (a bundle's own).
            self.settings_of((weights, cost));
        }
        self.state = State::Ready;
        self.phase = "ready".into();
        self.progress = 1.0;
        if fresh {
            // The address's view first, else the one a bundle was saved at.
            let bundle = self
                .loaded
                .as_ref()
                .and_then(|l| l.bundle_view.clone())
                .filter(|v| !v.is_empty())
                .map(|v| crate::app::link::Link::parse(&v).0);
            if let Some(link) = self.link_pending.take().or(bundle) {
                self.apply_link(&link, ctx);
            }
        }
    }

    /// Whether a new summary's timeline offers only the default levels: as the one on
    /// screen does (at first, yes).
    fn simplify_kept(&self) -> bool {
        (self.loaded.as_ref())
            .and_then(|l| l.summary.as_ref())
            .is_none_or(|s| s.view.simplify)
    }
}

/// The levels of a summary file from the worker (read back with serde: a malformed field
/// is an error that reaches the page).
/// Also its weights and cost.
pub(super) fn parse_summary(
    json: &str,
    n: usize,
) -> Result<(Levels, crate::flow::Weights, crate::flow::CostKind), String> {
    crate::io::summary_json::SummaryFile::parse(json)
        .and_then(|f| {
            let cost = crate::flow::CostKind::from_name(&f.cost)
                .ok_or_else(|| format!("its cost '{}' is not paper or localized", f.cost))?;
            Ok((f.levels(n)?, crate::flow::Weights(f.weights), cost))
        })
        .map_err(|e| format!("the summary from the worker is unusable: {e}; reload the page"))
}

/// What an open asks of the worker besides its files: the summary's settings and the
/// step the page will show first.
struct OpenAsk {
    weights: [f64; 4],
    cost: Option<String>,
    first: Option<crate::worker::steps::FirstStep>,
}

impl OpenAsk {
    /// The message that opens `files`, and the files it carries. One file that is not a
    /// snapshot is a zip or a bundle (the worker tells them apart by their first bytes);
    /// either way the worker reads each file where it lies, a slice at a time.
    fn message(
        &self,
        name: &str,
        files: &[(String, web_sys::Blob)],
    ) -> (ToWorker, Vec<web_sys::Blob>) {
        use crate::io::archive::{classify, EntryKind};
        let is_archive = files.len() == 1
            && !matches!(
                classify(&files[0].0),
                EntryKind::Mesh(_) | EntryKind::Sidecar
            );
        let (name, weights, cost, first) = (
            name.to_string(),
            self.weights,
            self.cost.clone(),
            self.first,
        );
        let blobs = files.iter().map(|f| f.1.clone()).collect();
        let msg = if is_archive {
            ToWorker::Open {
                name,
                weights,
                cost,
                first,
            }
        } else {
            ToWorker::Files {
                name,
                names: files.iter().map(|f| f.0.clone()).collect(),
                weights,
                cost,
                first,
            }
        };
        (msg, blobs)
    }
}

/// An open posted to the worker by the file picker's or a drop's own callback, the
/// moment the files are there, rather than by the next frame: where the page is drawn
/// on the CPU, that frame comes only once the one before is on screen, about 80 ms
/// later. Made by the frame that opened the picker or took the drop, for the worker it
/// had then.
pub(super) struct OpenNow {
    ask: OpenAsk,
    worker: web_sys::Worker,
    /// The worker's number then, and the page's now (a cancel starts another).
    mine: u64,
    epoch: Rc<std::cell::Cell<u64>>,
}

impl OpenNow {
    /// Posts the open of `files` to the worker, if it is still the one the page had;
    /// false where not (or the post failed): the frame opens them.
    pub(super) fn post(&self, name: &str, files: &[(String, web_sys::Blob)]) -> bool {
        if self.epoch.get() != self.mine {
            return false;
        }
        let (msg, blobs) = self.ask.message(name, files);
        let (v, transfer) = wire::envelope_with_blobs(&msg, &[], &blobs);
        self.worker
            .post_message_with_transfer(&v, &transfer)
            .is_ok()
    }
}
