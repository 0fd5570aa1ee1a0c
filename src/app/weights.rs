//! The four cost weights as the settings panel shows them: plain words, a tooltip each
//! with the paper's symbol, and text fields that change only when the visitor commits a
//! valid value (a drag across them changes nothing; a negative value is refused).

use crate::flow::Weights;

/// One weight as shown: a label, and a tooltip naming the paper's term.
#[derive(Clone, Copy, Debug)]
pub struct WeightInfo {
    /// Plain words.
    pub label: &'static str,
    /// What it does, with the paper's notation last.
    pub tooltip: &'static str,
}

/// The four weights, in the order of [`Weights`].
pub const WEIGHTS: [WeightInfo; 4] = [
    WeightInfo {
        label: "Keep steps similar in length",
        tooltip: "Higher: no step swallows many edits while others hold one. \
                  (The paper's w0 · St, the steps' temporal size.)",
    },
    WeightInfo {
        label: "Group edits close in time",
        tooltip: "Higher: edits made one after the other are grouped first. \
                  (w1 · Dt, the time gap between two steps.)",
    },
    WeightInfo {
        label: "Group edits that reshape the same surface",
        tooltip: "Higher: a step should remove about as much surface as it adds, as \
                  strokes over one region do, rather than mix reshaping with adding. \
                  (w2 · Sx, the balance of added and removed area.)",
    },
    WeightInfo {
        label: "Group edits close in space",
        tooltip: "Higher: edits on the same part of the model are grouped first. \
                  (w3 · Dx, the distance between the faces two steps change.)",
    },
];

/// Heading and tooltip of the weights' group.
pub const HEADING: &str = "How edits are grouped";
/// Tooltip of the heading.
pub const HEADING_TOOLTIP: &str = "The weights of the four terms of the cost that decides which \
     steps are merged first. Changing one summarizes the session again; the defaults are the \
     paper's (2, 1, 4, 14).";

/// The text fields of the weights and the last committed values.
#[derive(Clone, Debug)]
pub struct WeightFields {
    /// What each field shows (may be mid-edit).
    pub text: [String; 4],
    /// The weights in use.
    pub values: Weights,
    /// A message per field when its text was refused.
    pub errors: [Option<String>; 4],
}

impl Default for WeightFields {
    fn default() -> Self {
        WeightFields::new(Weights::default())
    }
}

/// Formats a weight for its field: no trailing zeros.
pub fn format_weight(w: f64) -> String {
    let s = format!("{w:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Parses a weight typed by the visitor: a finite number, 0 or more.
pub fn parse_weight(text: &str) -> Result<f64, String> {
    let t = text.trim().replace(',', ".");
    let v: f64 = t
        .parse()
        .map_err(|_| format!("'{}' is not a number", text.trim()))?;
    if !v.is_finite() {
        return Err("give a finite number".into());
    }
    if v < 0.0 {
        return Err(format!(
            "{} is negative: weights are 0 or more",
            format_weight(v)
        ));
    }
    Ok(v)
}

impl WeightFields {
    /// Fields showing `w`.
    pub fn new(w: Weights) -> WeightFields {
        WeightFields {
            text: w.0.map(format_weight),
            values: w,
            errors: Default::default(),
        }
    }

    /// Commits field `k`'s text (Enter, or the field lost focus). Returns the new weights
    /// when they changed (the caller re-summarizes); a refused text keeps the old value
    /// and leaves a message beside the field.
    pub fn commit(&mut self, k: usize) -> Option<Weights> {
        match parse_weight(&self.text[k]) {
            Ok(v) => {
                self.errors[k] = None;
                self.text[k] = format_weight(v);
                if v != self.values.0[k] {
                    self.values.0[k] = v;
                    return Some(self.values);
                }
                None
            }
            Err(e) => {
                self.errors[k] = Some(e);
                None
            }
        }
    }

    /// Back to the paper's weights; returns them when they differ from those in use.
    pub fn reset(&mut self) -> Option<Weights> {
        let changed = self.values != Weights::default();
        *self = WeightFields::default();
        changed.then_some(self.values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_commit_valid_values_and_refuse_negative_ones() {
        let mut f = WeightFields::default();
        assert_eq!(f.text, ["2", "1", "4", "14"].map(String::from));
        f.text[1] = " 4.5 ".into();
        assert_eq!(f.commit(1), Some(Weights([2.0, 4.5, 4.0, 14.0])));
        assert_eq!(f.text[1], "4.5");
        assert_eq!(f.commit(1), None, "no change, no re-summarize");
        f.text[2] = "-1".into();
        assert_eq!(f.commit(2), None);
        assert_eq!(f.values.0[2], 4.0, "a negative value is not applied");
        assert!(f.errors[2]
            .as_deref()
            .is_some_and(|e| e.contains("negative")));
        f.text[2] = "abc".into();
        assert_eq!(f.commit(2), None);
        assert!(f.errors[2]
            .as_deref()
            .is_some_and(|e| e.contains("not a number")));
        f.text[2] = "0,5".into();
        assert_eq!(f.commit(2), Some(Weights([2.0, 4.5, 0.5, 14.0])));
        assert!(f.errors[2].is_none());
        for bad in ["inf", "NaN"] {
            f.text[0] = bad.into();
            assert_eq!(f.commit(0), None, "{bad}");
        }
        assert_eq!(f.reset(), Some(Weights::default()));
        assert_eq!(f.reset(), None);
    }

    #[test]
    fn every_weight_has_plain_words_and_the_papers_symbol_in_its_tooltip() {
        for (w, sym) in WEIGHTS.iter().zip(["St", "Dt", "Sx", "Dx"]) {
            assert!(!w.label.contains(sym), "{}", w.label);
            assert!(w.tooltip.contains(sym), "{}", w.tooltip);
        }
        assert_eq!(format_weight(14.0), "14");
        assert_eq!(format_weight(0.125), "0.125");
    }
}
