//! Located access to XML attributes (roxmltree): every error names file, line:column, element,
//! attribute, value and what was expected.

use super::error::{Location, UrdfError};
use crate::model::Range;
use std::path::PathBuf;
use std::sync::Arc;

/// A parsed document plus the file name, to build locations.
pub(crate) struct Doc<'a, 'input> {
    pub doc: &'a roxmltree::Document<'input>,
    /// The file name, shared by every location built from this document.
    pub file: Arc<PathBuf>,
}

impl<'a, 'input> Doc<'a, 'input> {
    pub fn at(&self, node: roxmltree::Node) -> Location {
        let p = self.doc.text_pos_at(node.range().start);
        Location {
            file: self.file.clone(),
            line: p.row,
            col: p.col,
        }
    }
    pub fn file_only(&self) -> Location {
        Location {
            file: self.file.clone(),
            line: 0,
            col: 0,
        }
    }
    pub fn el<'n>(&'n self, node: roxmltree::Node<'a, 'input>) -> El<'n, 'a, 'input> {
        El { doc: self, node }
    }
}

/// The attribute `name` without a namespace: `fd:lead_m` is not `lead_m` (roxmltree's
/// `attribute("lead_m")` matches the local name in any namespace).
pub(crate) fn attr<'a>(node: roxmltree::Node<'a, '_>, name: &str) -> Option<&'a str> {
    node.attributes()
        .find(|a| a.namespace().is_none() && a.name() == name)
        .map(|a| a.value())
}

/// Reject attribute values longer than [`crate::limits::MAX_ATTRIBUTE_CHARS`] (a mesh
/// `filename` 4 096), so that names echoed in messages stay short.
pub(crate) fn check_attribute_lengths(doc: &Doc) -> Result<(), UrdfError> {
    let max = crate::limits::MAX_ATTRIBUTE_CHARS;
    for n in doc.doc.descendants().filter(|n| n.is_element()) {
        for a in n.attributes() {
            let limit = if a.name() == "filename" { 4096 } else { max };
            let len = a.value().chars().count();
            if len > limit {
                return Err(doc.el(n).bad(
                    a.name(),
                    a.value(),
                    format!(
                        "at most {limit} characters (this one has {len}; names and numbers are \
                         short; see docs/limits.md)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Reject elements nested deeper than `max` (the root element is depth 1), at the first
/// element that is too deep.
pub(crate) fn check_depth(doc: &Doc, max: usize) -> Result<(), UrdfError> {
    // depth by node id, in document order (a parent comes before its children): no recursion
    let mut depth = vec![0u32; doc.doc.descendants().count() + 1];
    for n in doc.doc.descendants() {
        let d = n.parent().map_or(0, |p| depth[p.id().get_usize()] + 1);
        depth[n.id().get_usize()] = d;
        // the document node is depth 0, the root element 1
        if n.is_element() && d as usize > max {
            return Err(UrdfError::Urdf {
                at: doc.at(n),
                message: format!(
                    "<{}> is nested {d} elements deep; expected at most {max} levels \
                     (a URDF nests about 5; see docs/limits.md)",
                    crate::limits::shorten(n.tag_name().name())
                ),
            });
        }
    }
    Ok(())
}

/// One element with located attribute readers.
pub(crate) struct El<'n, 'a, 'input> {
    pub doc: &'n Doc<'a, 'input>,
    pub node: roxmltree::Node<'a, 'input>,
}

impl<'n, 'a, 'input> El<'n, 'a, 'input> {
    pub fn name(&self) -> String {
        crate::limits::shorten(self.node.tag_name().name()).into_owned()
    }

    pub fn at(&self) -> Location {
        self.doc.at(self.node)
    }

    /// The element's tag with its `name` attribute if it has one, e.g. `joint name="table_joint"`.
    pub fn named(&self) -> String {
        match crate::urdf::xml::attr(self.node, "name") {
            Some(n) => format!("{} name=\"{}\"", self.name(), crate::limits::shorten(n)),
            None => self.name(),
        }
    }

    /// The raw attribute, or a `MissingAttribute` error.
    pub fn str(&self, attr: &str, expected: impl Into<String>) -> Result<&'a str, UrdfError> {
        crate::urdf::xml::attr(self.node, attr).ok_or_else(|| UrdfError::MissingAttribute {
            at: self.at(),
            element: self.name(),
            attribute: attr.to_string(),
            expected: expected.into(),
        })
    }

    /// Where attribute `attr` is written (the element's start if it is absent).
    pub fn attr_at(&self, attr: &str) -> Location {
        match self
            .node
            .attributes()
            .find(|a| a.namespace().is_none() && a.name() == attr)
        {
            Some(a) => {
                let p = self.doc.doc.text_pos_at(a.range().start);
                Location {
                    file: self.doc.file.clone(),
                    line: p.row,
                    col: p.col,
                }
            }
            None => self.at(),
        }
    }

    /// A `BadValue` error for `attr` of this element, located at the attribute.
    pub fn bad(&self, attr: &str, value: &str, expected: impl Into<String>) -> UrdfError {
        UrdfError::BadValue {
            at: self.attr_at(attr),
            element: self.name(),
            attribute: attr.to_string(),
            // a 20 MB attribute is not echoed in full
            value: crate::limits::shorten(value).into_owned(),
            expected: expected.into(),
        }
    }

    /// A number in `range`.
    pub fn f64(&self, attr: &str, range: Range) -> Result<f64, UrdfError> {
        let raw = self.str(attr, range.expected())?;
        self.parse_f64(attr, raw, range)
    }

    /// An optional number in `range` (`None` if the attribute is absent).
    pub fn opt_f64(&self, attr: &str, range: Range) -> Result<Option<f64>, UrdfError> {
        crate::urdf::xml::attr(self.node, attr)
            .map(|raw| self.parse_f64(attr, raw, range))
            .transpose()
    }

    fn parse_f64(&self, attr: &str, raw: &str, range: Range) -> Result<f64, UrdfError> {
        let v: f64 = raw
            .trim()
            .parse()
            .map_err(|_| self.bad(attr, raw, range.expected()))?;
        if !range.holds(v) {
            return Err(self.bad(attr, raw, range.expected()));
        }
        Ok(v)
    }

    /// An optional vector of three numbers, each in `range`; `nonzero` also rejects (0, 0, 0).
    pub fn opt_vec3(
        &self,
        attr: &str,
        range: Range,
        nonzero: bool,
    ) -> Result<Option<[f64; 3]>, UrdfError> {
        let Some(raw) = crate::urdf::xml::attr(self.node, attr) else {
            return Ok(None);
        };
        let expected = || {
            let each = range
                .expected()
                .replacen("a finite number", "finite numbers", 1);
            format!(
                "three {each} separated by spaces{}",
                if nonzero { ", not all zero" } else { "" }
            )
        };
        let parts: Vec<&str> = raw.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(self.bad(attr, raw, expected()));
        }
        let mut v = [0.0; 3];
        for (k, p) in parts.iter().enumerate() {
            v[k] = p.parse().map_err(|_| self.bad(attr, raw, expected()))?;
            if !range.holds(v[k]) {
                return Err(self.bad(attr, raw, expected()));
            }
        }
        if nonzero && v.iter().all(|x| *x == 0.0) {
            return Err(self.bad(attr, raw, expected()));
        }
        Ok(Some(v))
    }

    /// A number given in degrees, in `range_deg`, returned in radians.
    pub fn deg(&self, attr: &str, range_deg: Range) -> Result<f64, UrdfError> {
        Ok(self.f64(attr, range_deg)?.to_radians())
    }

    /// An integer ≥ `min`.
    pub fn usize(&self, attr: &str, min: usize) -> Result<usize, UrdfError> {
        let expected = || format!("a whole number ≥ {min}");
        let raw = self.str(attr, expected())?;
        let v: usize = raw
            .trim()
            .parse()
            .map_err(|_| self.bad(attr, raw, expected()))?;
        if v < min {
            return Err(self.bad(attr, raw, expected()));
        }
        Ok(v)
    }

    /// Reject attributes not in `allowed` (a misspelt optional attribute would be ignored).
    pub fn only_attributes(&self, allowed: &[&str]) -> Result<(), UrdfError> {
        match self
            .node
            .attributes()
            .find(|a| a.namespace().is_none() && !allowed.contains(&a.name()))
        {
            Some(a) => Err(UrdfError::UnknownAttribute {
                at: self.attr_at(a.name()),
                element: self.name(),
                attribute: crate::limits::shorten(a.name()).into_owned(),
                expected: allowed.join(", "),
            }),
            None => Ok(()),
        }
    }

    /// The single child element `tag`, or a `MissingElement` error saying what it should hold.
    pub fn child(
        &self,
        tag: &'static str,
        expected: impl Into<String>,
    ) -> Result<El<'n, 'a, 'input>, UrdfError> {
        self.opt_child(tag)?
            .ok_or_else(|| UrdfError::MissingElement {
                at: self.at(),
                element: tag,
                parent: self.named(),
                expected: expected.into(),
            })
    }

    /// The child element `tag`, if present; an error if there are two.
    pub fn opt_child(&self, tag: &str) -> Result<Option<El<'n, 'a, 'input>>, UrdfError> {
        let mut it = self
            .node
            .children()
            .filter(|c| c.is_element() && c.has_tag_name(tag));
        let first = it.next();
        if let Some(second) = it.next() {
            return Err(UrdfError::UnexpectedElement {
                at: self.doc.at(second),
                element: tag.to_string(),
                parent: self.name(),
                expected: format!("at most one <{tag}> inside <{}>", self.name()),
            });
        }
        Ok(first.map(|node| El {
            doc: self.doc,
            node,
        }))
    }

    /// All child elements.
    pub fn elements(&self) -> Vec<El<'n, 'a, 'input>> {
        self.node
            .children()
            .filter(|c| c.is_element())
            .map(|node| El {
                doc: self.doc,
                node,
            })
            .collect()
    }

    /// All child elements `tag`.
    pub fn children(&self, tag: &'static str) -> Vec<El<'n, 'a, 'input>> {
        self.node
            .children()
            .filter(|c| c.is_element() && c.has_tag_name(tag))
            .map(|node| El {
                doc: self.doc,
                node,
            })
            .collect()
    }
}
