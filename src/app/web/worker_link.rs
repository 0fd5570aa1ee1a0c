//! The page's end of the worker: starting it, queueing messages until it is ready,
//! and restarting it on cancel (messages of a stopped worker are dropped).

use super::*;

/// A request to the worker unanswered this long (it crashed, or is stuck) is given up,
/// and the page does the work itself (a step's highlight, a level's measure).
pub(super) const WORKER_GIVE_UP_MS: f64 = 60_000.0;

/// The frame a message from the worker asks for.
enum Repaint {
    /// The next.
    Now,
    /// One within `progress_every`.
    Later,
    /// None of its own.
    No,
}

/// The worker and its message queue. Cancel terminates it and starts a fresh one; a
/// message the old one posted before it was stopped is dropped (each worker has its own
/// number, `epoch`).
pub(super) struct WorkerLink {
    pub(super) worker: web_sys::Worker,
    pub(super) epoch: Rc<std::cell::Cell<u64>>,
    pub(super) ready: bool,
    pub(super) queued: Vec<(JsValue, Array)>,
    pub(super) inbox: Inbox,
    pub(super) ctx: egui::Context,
    /// How often progress is redrawn.
    pub(super) progress_every: Rc<std::cell::Cell<std::time::Duration>>,
    pub(super) halves: super::arrival::Halves,
    pub(super) _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    pub(super) _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl WorkerLink {
    pub(super) fn spawn(
        inbox: Inbox,
        ctx: egui::Context,
        epoch: Rc<std::cell::Cell<u64>>,
        progress_every: Rc<std::cell::Cell<std::time::Duration>>,
        halves: super::arrival::Halves,
    ) -> Result<WorkerLink, String> {
        let worker = web_sys::Worker::new(&base_url("worker_loader.js"))
            .map_err(|e| format!("could not start the worker: {e:?}"))?;
        let mine = epoch.get();
        let (ib, c, current) = (inbox.clone(), ctx.clone(), epoch.clone());
        let (every, arrival) = (progress_every.clone(), halves.clone());
        let on_message =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |ev: web_sys::MessageEvent| {
                if current.get() != mine {
                    return; // from a worker stopped since
                }
                let msg = match wire::open_js::<ToPage>(&ev.data(), "the worker") {
                    Ok((m, buffers, _)) => Msg::Worker(m, buffers),
                    Err(e) => Msg::Error(e),
                };
                // Progress (and the news of spare helpers) repaints at most every
                // `progress_every`: where the page renders on the CPU, every repaint
                // competes with the worker. So does a summary whose session is still
                // being decoded: the decoding's end asks for the frame.
                // A session's encoding shows nothing: read by the next frame, whenever
                // it comes.
                let repaint = match &msg {
                    Msg::Worker(ToPage::Progress { .. } | ToPage::Spares { .. }, _) => {
                        Repaint::Later
                    }
                    Msg::Worker(ToPage::Summary { .. }, _) if !arrival.summary_came() => {
                        Repaint::Later
                    }
                    Msg::Worker(ToPage::Pieces { .. }, _) => Repaint::No,
                    _ => Repaint::Now,
                };
                ib.borrow_mut().push_back(msg);
                match repaint {
                    Repaint::Now => c.repaint_once(),
                    Repaint::Later => c.request_repaint_after(every.get()),
                    Repaint::No => {}
                }
            });
        let (ib, c, current) = (inbox.clone(), ctx.clone(), epoch.clone());
        let on_error =
            Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |ev: web_sys::ErrorEvent| {
                if current.get() != mine {
                    return;
                }
                ib.borrow_mut().push_back(Msg::Error(format!(
                    "the summarizing worker crashed: {}",
                    ev.message()
                )));
                c.repaint_once();
            });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        Ok(WorkerLink {
            worker,
            epoch,
            ready: false,
            queued: Vec::new(),
            inbox,
            ctx,
            progress_every,
            halves,
            _on_message: on_message,
            _on_error: on_error,
        })
    }

    /// Posts `msg` with its `buffers` (copied once into JS, then moved to the worker).
    pub(super) fn send(&mut self, msg: &ToWorker, buffers: &[&[u8]]) {
        let (v, transfer) = wire::envelope(msg, buffers);
        self.post(v, transfer);
    }

    /// Posts `msg` with buffers the page keeps (copied to the worker, not transferred).
    pub(super) fn send_kept(&mut self, msg: &ToWorker, buffers: &[js_sys::Uint8Array]) {
        let buffers: Vec<js_sys::ArrayBuffer> = buffers.iter().map(|b| b.buffer()).collect();
        let (v, _) = wire::envelope_js(msg, &buffers, &[]);
        self.post(v, Array::new());
    }

    /// Posts `msg` with files as the browser holds them (the worker reads them where
    /// they lie; nothing is copied into the page's memory).
    pub(super) fn send_blobs(&mut self, msg: &ToWorker, blobs: &[web_sys::Blob]) {
        let (v, transfer) = wire::envelope_with_blobs(msg, &[], blobs);
        self.post(v, transfer);
    }

    fn post(&mut self, v: JsValue, transfer: Array) {
        if !self.ready {
            self.queued.push((v, transfer));
            return;
        }
        if let Err(e) = self.worker.post_message_with_transfer(&v, &transfer) {
            self.inbox
                .borrow_mut()
                .push_back(Msg::Error(format!("could not reach the worker: {e:?}")));
        }
    }

    pub(super) fn on_ready(&mut self) {
        self.ready = true;
        for (v, t) in std::mem::take(&mut self.queued) {
            self.post(v, t);
        }
    }

    pub(super) fn restart(&mut self) -> Result<(), String> {
        self.worker.terminate();
        self.epoch.set(self.epoch.get() + 1);
        // What the old worker said and the page has not read yet is void too.
        self.inbox
            .borrow_mut()
            .retain(|m| !matches!(m, Msg::Worker(..) | Msg::Error(_)));
        *self = WorkerLink::spawn(
            self.inbox.clone(),
            self.ctx.clone(),
            self.epoch.clone(),
            self.progress_every.clone(),
            self.halves.clone(),
        )?;
        Ok(())
    }
}
