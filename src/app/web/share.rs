//! Sharing: the view kept in the address (a history entry for each level or step, the
//! current entry updated for the camera and the settings, back/forward followed), the
//! link and embed code copied, a `.3dflow` bundle saved (the worker writes it) and the
//! selected step saved as GLB.

use super::*;
use crate::app::link::{embed_code, CameraView, Link};

/// What the address shows, as last written.
#[derive(Default)]
pub(super) struct Address {
    /// The fragment written (without `#`).
    pub(super) fragment: String,
    /// The link it was written from.
    pub(super) link: Option<Link>,
    /// When it was written (ms), to update the current entry at most every 300 ms.
    pub(super) written_at: f64,
    /// A playback (or a recording) has moved through the steps since the entry was
    /// begun: the step it stops at updates the entry too.
    pub(super) played: bool,
}

/// The fragment of the page's address (without `#`).
pub(super) fn location_fragment() -> String {
    window()
        .location()
        .hash()
        .unwrap_or_default()
        .trim_start_matches('#')
        .to_string()
}

impl ThreeFlowApp {
    /// The view on screen as a link (none without a summary).
    pub(super) fn current_link(&self) -> Option<Link> {
        let s = self.loaded.as_ref()?.summary.as_ref()?;
        let c = self.camera_wanted.unwrap_or(CameraView {
            yaw: self.camera.yaw,
            pitch: self.camera.pitch,
            distance: self.camera.distance,
            target: self.camera.target.to_array(),
        });
        Some(Link {
            select: Some((s.view.rows.get(s.view.row).copied()?, s.view.step)),
            camera: Some(c),
            display: Display {
                legend: false,
                ..self.display
            },
            weights: self.weights.values,
            cost: self.cost,
        })
    }

    /// Shows `link`: display options, weights, selection, then the camera.
    pub(super) fn apply_link(&mut self, link: &Link, ctx: &egui::Context) {
        for c in link.commands(&self.display, self.weights.values, self.cost) {
            self.run(c, ctx);
        }
        self.address.fragment = link.to_fragment();
        self.address.link = Some(link.clone());
    }

    /// A fragment arrived from back/forward or a hand-edited address.
    pub(super) fn follow_address(&mut self, fragment: String, ctx: &egui::Context) {
        if fragment == self.address.fragment {
            return;
        }
        let (link, problems) = Link::parse(&fragment);
        for p in problems {
            web_sys::console::warn_1(&JsValue::from_str(&format!("address: {p}")));
        }
        if self.has_summary() {
            self.apply_link(&link, ctx);
        } else {
            self.link_pending = Some(link);
        }
    }

    /// Once a frame: the address follows the view. A new level or step is a new history
    /// entry (not while playing or recording); the camera and the settings update the
    /// current one, at most every 300 ms.
    pub(super) fn sync_address(&mut self, ctx: &egui::Context) {
        if self.state != State::Ready || self.link_pending.is_some() {
            return;
        }
        let Some(link) = self.current_link() else {
            return;
        };
        // Playback and a recording move through the steps by themselves: they update the
        // current entry, so that Back is not a walk through every step played.
        let playing = self.recording.is_some()
            || self.clip_export.is_some()
            || self
                .loaded
                .as_ref()
                .and_then(|l| l.summary.as_ref())
                .is_some_and(|s| s.view.playing);
        // Where a playback stopped is the entry it played in too: Back after it goes to
        // the step before it, however the last step played fell against the 300 ms.
        self.address.played = playing || self.address.played;
        let fragment = link.to_fragment();
        if fragment == self.address.fragment {
            // Stopped where the entry says: the next move is a new entry again.
            self.address.played = playing;
            return;
        }
        let now = now_ms();
        let moved = !self.address.played
            && self
                .address
                .link
                .as_ref()
                .is_some_and(|l| link.moves_from(l));
        if !moved && now - self.address.written_at < 300.0 {
            ctx.request_repaint_after(std::time::Duration::from_millis(320));
            return;
        }
        let url = format!("#{fragment}");
        let written = window().history().and_then(|h| {
            if moved {
                h.push_state_with_url(&JsValue::NULL, "", Some(&url))
            } else {
                h.replace_state_with_url(&JsValue::NULL, "", Some(&url))
            }
        });
        if let Err(e) = written {
            web_sys::console::warn_2(&JsValue::from_str("address not updated"), &e);
        }
        self.bridge.borrow_mut().embed = Some(self.embed_code_for(&link));
        self.address = Address {
            fragment,
            link: Some(link),
            written_at: now,
            played: playing,
        };
    }

    /// The embed code of `link`: the page's address, the session's, the fragment.
    fn embed_code_for(&self, link: &Link) -> String {
        let loc = window().location();
        let page = format!(
            "{}{}",
            loc.origin().unwrap_or_default(),
            loc.pathname().unwrap_or_default()
        );
        embed_code(
            &page,
            self.session_url.as_deref().unwrap_or("SESSION_URL"),
            link,
        )
    }

    /// Copies the address of the view on screen.
    pub(super) fn copy_link(&mut self, ctx: &egui::Context) {
        let Some(link) = self.current_link() else {
            return;
        };
        let loc = window().location();
        let mut url = format!(
            "{}{}",
            loc.origin().unwrap_or_default(),
            loc.pathname().unwrap_or_default()
        );
        if let Some(s) = &self.session_url {
            url.push_str(&format!("?url={s}"));
        }
        let frag = link.to_fragment();
        if !frag.is_empty() {
            url.push('#');
            url.push_str(&frag);
        }
        ctx.copy_text(url);
        self.notice = Some((
            if self.session_url.is_some() {
                "link copied".to_string()
            } else {
                "link copied: it opens this view of a session opened from a web address; put the session (or its .3dflow) online and open it with ?url= to share it".to_string()
            },
            now_ms(),
        ));
    }

    /// Copies the `<iframe>` of the view on screen.
    pub(super) fn copy_embed(&mut self, ctx: &egui::Context) {
        let Some(link) = self.current_link() else {
            return;
        };
        let code = self.embed_code_for(&link);
        self.bridge.borrow_mut().embed = Some(code.clone());
        ctx.copy_text(code);
        self.notice = Some((
            if self.session_url.is_some() {
                "embed code copied".to_string()
            } else {
                "embed code copied: replace SESSION_URL with where you put the session's .3dflow (or zip)".to_string()
            },
            now_ms(),
        ));
    }

    /// Asks the worker for a `.3dflow` bundle of the session and summary on screen.
    pub(super) fn save_bundle(&mut self) {
        if self.busy() {
            self.notice = Some(("wait for the summary, then save".into(), now_ms()));
            return;
        }
        let Some(l) = self.loaded.as_ref() else {
            return;
        };
        let Some(s) = l.summary.as_ref() else {
            return;
        };
        let msg = ToWorker::Bundle {
            name: l.file.clone(),
            summary: s.json.clone(),
            view: self.address.fragment.clone(),
        };
        match &mut self.link {
            Some(link) => {
                link.send(&msg, &[]);
                self.notice = Some(("writing the .3dflow bundle…".into(), now_ms()));
            }
            None => self.set_error("the summarizing worker is not running; reload the page".into()),
        }
    }

    /// Saves the selected step's after-mesh as GLB, its highlight as vertex colours.
    pub(super) fn export_step(&mut self) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        // Where the worker holds the session alone, the command waited for it.
        let (Some(s), Some(session)) = (l.summary.as_mut(), &l.session) else {
            return;
        };
        let Some(index) = &s.index else {
            return;
        };
        let display = Display {
            show: Show::After,
            ..self.display
        };
        let sel = l.filter.selection();
        let drawn = crate::app::step_cache::draw_step(
            session,
            &s.levels,
            index,
            &mut s.view,
            &display,
            sel,
        );
        let level = s.view.rows.get(s.view.row).copied().unwrap_or(1);
        let stem = l.file.rsplit_once('.').map_or(l.file.as_str(), |(a, _)| a);
        let stem = stem.rsplit('/').next().unwrap_or(stem);
        let name = format!("{stem}-level{level}-step{}.glb", s.view.step + 1);
        let glb = crate::app::export::step_glb(session, &drawn.mesh.vertices, &name);
        let saved = save_bytes(&name, &glb, "model/gltf-binary");
        self.report(saved);
    }
}
