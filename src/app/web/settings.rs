//! The settings panel: the cost weights in plain words, display options, exports.

use super::*;

impl ThreeFlowApp {
    pub(super) fn settings_ui(&mut self, ui: &mut egui::Ui) {
        let has = self.has_summary();
        let busy = self.busy();
        ui.heading("Settings");
        ui.label(weights::HEADING)
            .on_hover_text(weights::HEADING_TOOLTIP);
        for k in 0..4 {
            let info = weights::WEIGHTS[k];
            ui.horizontal(|ui| {
                let field = ui
                    .add_enabled(
                        has,
                        egui::TextEdit::singleline(&mut self.weights.text[k]).desired_width(44.0),
                    )
                    .on_hover_text(info.tooltip);
                if k == 1 {
                    self.controls.push(("weightField1", field.rect));
                }
                ui.add(egui::Label::new(info.label).wrap())
                    .on_hover_text(info.tooltip);
                // Committed on Enter or when the field loses focus; never while typing
                // or dragging across it.
                if field.lost_focus() && self.weights.commit(k).is_some() {
                    self.resummarize_pending = true;
                }
            });
            if let Some(e) = &self.weights.errors[k] {
                ui.colored_label(rgb(theme::ERROR_TEXT), e);
            }
        }
        ui.horizontal_wrapped(|ui| {
            if ui
                .add_enabled(has && !busy, egui::Button::new("Re-summarize"))
                .on_hover_text("Summarize the session again with these weights")
                .clicked()
            {
                self.resummarize();
            }
            if ui
                .add_enabled(has, egui::Button::new("Default weights"))
                .on_hover_text("The paper's weights: 2, 1, 4, 14")
                .clicked()
                && self.weights.reset().is_some()
            {
                self.resummarize_pending = true;
            }
        });
        ui.separator();
        let mut simplify = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.view.simplify)
            .unwrap_or(true);
        if ui
            .add_enabled(has, egui::Checkbox::new(&mut simplify, "Fewer rows"))
            .on_hover_text(
                "Offer every level of 1–20 steps, the odd ones to 49, and every edit, half, \
                 a quarter… of them; off: every level",
            )
            .changed()
        {
            self.apply(Command::SetSimplify(simplify));
        }
        ui.checkbox(&mut self.highlight, "Highlight changes")
            .on_hover_text("Colour what the selected step changed");
        ui.checkbox(&mut self.wireframe, "Wireframe")
            .on_hover_text("Draw every edge, the step's new faces' edges in gold");
        ui.checkbox(&mut self.strokes, "Brush strokes")
            .on_hover_text("Strokes recorded in the sidecars of the steps shown");
        ui.horizontal_wrapped(|ui| {
            ui.label("Colour strength")
                .on_hover_text("How far a face moved, relative to the largest move of…");
            ui.radio_value(&mut self.global_rescale, false, "this step")
                .on_hover_text("…the selected step");
            ui.radio_value(&mut self.global_rescale, true, "this level")
                .on_hover_text("…every step of the selected level");
        });
        ui.horizontal(|ui| {
            ui.label("Shading");
            ui.radio_value(&mut self.matcap, false, "lit");
            ui.radio_value(&mut self.matcap, true, "matcap");
        });
        ui.separator();
        let json = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.json.clone());
        let export = ui
            .add_enabled(json.is_some(), egui::Button::new("Export summary.json"))
            .on_hover_text("The summary as data: merges, levels, the order of every level");
        self.controls.push(("exportButton", export.rect));
        if export.clicked() {
            if let Some(j) = json {
                self.report(save_bytes("summary.json", j.as_bytes(), "application/json"));
            }
        }
        let addon = ui.button("Blender recorder add-on").on_hover_text(
            "Record your own sessions: install this zip in Blender \
             (Edit › Preferences › Add-ons › Install), then Start in the 3DFlow sidebar tab",
        );
        self.addon_button = Some(addon.rect);
        if addon.clicked() {
            self.report(save_bytes(
                "threedflow_recorder.zip",
                crate::io::addon::addon_zip(),
                "application/zip",
            ));
        }
        ui.separator();
        ui.small(format!("renderer: {}", self.renderer));
        ui.small("Files never leave this computer.");
    }
}
