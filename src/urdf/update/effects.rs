//! Effect switches (`<effects enabled>`) and effect elements (`<payload>`, `<preload>`, …):
//! ids appended or removed, elements the file lacks written whole before `<effects>`.

use super::compare::{number, value_at, Seg};
use super::inertial::payload_attrs;
use super::{attr_text, Edit, Writer, EFFECT_ELEMENTS};
use crate::model::{DriveModel, Effect, EffectSet};
use crate::urdf::error::UrdfError;
use crate::urdf::schema;
use crate::urdf::sources::attribute;
use serde_json::Value;

impl Writer<'_, '_, '_> {
    /// A file's `<preload>` without `reference_preload_n` has the reference `preload_n +
    /// residual_preload_n` (extension.rs); if the updated values break that, write it.
    pub(super) fn preload_reference(&mut self, up: &DriveModel, upj: &Value) {
        let (Some(node), Some(p)) = (self.child(self.fd, "preload"), &up.preload) else {
            return;
        };
        if crate::urdf::xml::attr(node, "reference_preload_n").is_none()
            && p.reference_preload != p.preload + p.residual_preload
        {
            let v = value_at(
                upj,
                &[
                    Seg::Key("preload".into()),
                    Seg::Key("reference_preload".into()),
                ],
            );
            if let Some(text) = attr_text("reference_preload_n", v) {
                self.set(node, "reference_preload_n", text);
            }
        }
    }

    /// Switch effects on (appended to the list) or off (removed from it).
    pub(super) fn effects(&mut self, base: &EffectSet, up: &EffectSet) -> Result<(), UrdfError> {
        let Some(node) = self.child(self.fd, "effects") else {
            return Err(self.cannot(None, "effects", &Value::Null, "no <effects> element"));
        };
        let old = crate::urdf::xml::attr(node, "enabled").unwrap_or("");
        let tokens: Vec<&str> = old
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .collect();
        let kept: Vec<&str> = tokens
            .iter()
            .copied()
            .filter(|t| t.parse::<Effect>().is_ok_and(|e| up.has(e)))
            .collect();
        let added: Vec<&str> =
            up.0.iter()
                .filter(|e| !base.has(**e))
                .map(|e| e.id())
                .collect();
        let new = if kept.len() == tokens.len() {
            let old = old.trim_end();
            let sep = if old.trim().is_empty() { "" } else { " " };
            format!("{old}{sep}{}", added.join(" "))
        } else {
            kept.into_iter().chain(added).collect::<Vec<_>>().join(" ")
        };
        self.set(node, "enabled", new);
        Ok(())
    }

    /// Write effect element `tag`, which the file lacks, before `<effects>`.
    pub(super) fn insert_element(
        &mut self,
        tag: &str,
        up: &DriveModel,
        upj: &Value,
    ) -> Result<(), UrdfError> {
        let v = value_at(upj, &[Seg::Key(tag.into())]);
        let mut attrs: Vec<(&str, String)> = Vec::new();
        if tag == "payload" {
            if let Some(p) = &up.payload {
                let a = payload_attrs(p).map_err(|p| self.cannot(None, "payload.mass", v, p))?;
                attrs.extend(a.iter().map(|(k, x)| (*k, number(*x))));
            }
        } else if let Value::Object(o) = v {
            for (leaf, x) in o {
                let field = format!("{tag}.{leaf}");
                let attr = attribute(tag, leaf)
                    .ok_or_else(|| self.cannot(None, &field, x, "no attribute holds it"))?;
                let text = attr_text(attr, x).ok_or_else(|| {
                    self.cannot(
                        None,
                        &field,
                        x,
                        format!("not a value <{tag} {attr}> can hold"),
                    )
                })?;
                attrs.push((attr, text));
            }
        }
        let order = schema::attributes_of(tag);
        attrs.sort_by_key(|(a, _)| order.iter().position(|o| o == a));
        let what = match EFFECT_ELEMENTS.iter().find(|(t, _)| *t == tag) {
            Some((_, Some(e))) => format!("the parameters of {}", e.id()),
            _ => format!("<{tag}>"),
        };
        let element = format!(
            "<{tag} {}/>",
            attrs
                .iter()
                .map(|(a, t)| format!("{a}=\"{t}\""))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let Some(effects) = self.child(self.fd, "effects") else {
            return Err(self.cannot(None, tag, v, "no <effects> element to write it before"));
        };
        let start = effects.range().start;
        let line = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let indent = &self.text[line..start];
        let comment = format!("<!-- added by feeddrive diagnose: {what} -->");
        let edit = if indent.trim().is_empty() {
            Edit {
                at: line..line,
                text: format!("{indent}{comment}\n{indent}{element}\n"),
            }
        } else {
            Edit {
                at: start..start,
                text: format!("{comment}{element}"),
            }
        };
        self.edits.push(edit);
        Ok(())
    }
}
