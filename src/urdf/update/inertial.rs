//! The mass properties the file holds in its links' `<inertial>`s (`table.mass`,
//! `motor.inertia`) and in `<payload>`.

use super::compare::{number, value_at, Seg};
use super::{Writer, ROUND_TRIP_TOLERANCE};
use crate::model::{MassProperties, PayloadSpec};
use crate::urdf::error::UrdfError;
use crate::urdf::tree::link_mass;
use roxmltree::Node;
use serde_json::Value;

/// `<payload>`'s attributes (it holds a diagonal inertia only).
pub(super) fn payload_attrs(p: &PayloadSpec) -> Result<[(&'static str, f64); 7], String> {
    let (m, i) = (&p.mass, &p.mass.inertia);
    let big = i.amax();
    for (r, c) in [(0, 1), (0, 2), (1, 2)] {
        let off = i[(r, c)].abs().max(i[(c, r)].abs());
        if off > ROUND_TRIP_TOLERANCE * big {
            return Err(format!(
                "<payload> holds a diagonal inertia (ixx_kgm2 iyy_kgm2 izz_kgm2) only; this one \
                 has a product of inertia {} kg·m² (entry ({r}, {c})); expected a payload with \
                 principal axes along the table's",
                i[(r, c)]
            ));
        }
    }
    Ok([
        ("mass_kg", m.mass),
        ("com_x_m", m.com.x),
        ("com_y_m", m.com.y),
        ("com_z_m", m.com.z),
        ("ixx_kgm2", i[(0, 0)]),
        ("iyy_kgm2", i[(1, 1)]),
        ("izz_kgm2", i[(2, 2)]),
    ])
}

impl Writer<'_, '_, '_> {
    /// Scale `<mass value>` by `mass_factor` and the six `<inertia>` attributes by
    /// `inertia_factor` in link `name`'s `<inertial>`.
    pub(super) fn scale_inertial(
        &mut self,
        name: &str,
        mass_factor: f64,
        inertia_factor: f64,
    ) -> Result<(), UrdfError> {
        let Some(link) = self.link(name) else {
            return Ok(());
        };
        let Some(inertial) = self.child(link, "inertial") else {
            return Ok(()); // no mass, nothing to scale
        };
        let mut todo: Vec<(Node, &str, f64)> = Vec::new();
        if let Some(m) = self.child(inertial, "mass") {
            todo.push((m, "value", mass_factor));
        }
        if let Some(t) = self.child(inertial, "inertia") {
            for a in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                todo.push((t, a, inertia_factor));
            }
        }
        for (node, attr, f) in todo {
            let Some(raw) = crate::urdf::xml::attr(node, attr) else {
                continue;
            };
            // checked by the loader
            let x: f64 = raw.trim().parse().map_err(|_| {
                self.cannot(
                    Some(node),
                    &format!("link {name} <{} {attr}>", node.tag_name().name()),
                    &Value::String(raw.into()),
                    "not a number",
                )
            })?;
            if x * f != x {
                self.set(node, attr, number(x * f));
            }
        }
        Ok(())
    }

    /// `table.mass`: a uniform scaling of the links fixed to the table.
    pub(super) fn table_mass(
        &mut self,
        base: &MassProperties,
        up: &MassProperties,
        upj: &Value,
    ) -> Result<(), UrdfError> {
        let model = &self.drive.model;
        let f = up.mass / base.mass;
        let gyration = (base.inertia.trace() / base.mass).sqrt();
        let length = gyration.max(base.com.norm());
        let node = self.link(&model.table.link);
        let bad = |field: &str, what: &str| {
            self.cannot(
                node,
                field,
                value_at(upj, &[Seg::Key("table".into()), Seg::Key("mass".into())]),
                format!(
                    "the table's mass properties are those of its links' <inertial>s; only a \
                     uniform scaling (mass and inertia by one factor, here {f}, the centre of \
                     mass unchanged) can be written, but the {what}"
                ),
            )
        };
        if (up.com - base.com).norm() > ROUND_TRIP_TOLERANCE * length {
            return Err(bad("table.mass.com", "centre of mass moved"));
        }
        if (up.inertia - base.inertia * f).norm() > ROUND_TRIP_TOLERANCE * up.inertia.norm() {
            return Err(bad(
                "table.mass.inertia",
                "inertia is not the old one times the mass ratio",
            ));
        }
        let b = self.drive.tree.body_of(&model.table.link);
        let links = b.map_or_else(Vec::new, |b| self.drive.tree.bodies[b].links.clone());
        for l in &links {
            self.scale_inertial(l, f, f)?;
        }
        Ok(())
    }

    /// `motor.inertia`: the `<inertia>` of the links fixed to the rotor, scaled by one factor.
    pub(super) fn motor_inertia(&mut self, target: f64) -> Result<(), UrdfError> {
        let (tree, model) = (&self.drive.tree, &self.drive.model);
        let links = tree
            .body_of(&model.motor.link)
            .map_or_else(Vec::new, |b| tree.bodies[b].links.clone());
        // polar inertia about the body's x axis = Σ own inertia + Σ m·(y² + z²)
        // (the parallel-axis theorem, as the loader computes it in assemble.rs)
        let (mut own, mut offset) = (0.0, 0.0);
        for l in &links {
            let (Some(link), Some((_, pose))) = (
                self.drive.robot.links.iter().find(|k| &k.name == l),
                tree.link_in_body.get(l),
            ) else {
                continue;
            };
            let r = pose.rotation.to_rotation_matrix().into_inner();
            let mp = link_mass(link).transformed(&r, &pose.translation.vector);
            own += mp.inertia[(0, 0)];
            offset += mp.mass * (mp.com.y.powi(2) + mp.com.z.powi(2));
        }
        let g = (target - offset) / own;
        if !(own > 0.0 && g.is_finite() && g > 0.0) {
            return Err(self.cannot(
                self.link(&model.motor.link),
                "motor.inertia",
                &Value::from(target),
                format!(
                    "it is written by scaling the <inertia> of the rotor's links [{}] (their \
                     masses stay): their own polar inertia is {own} kg·m² and their masses off \
                     the axis add {offset} kg·m², so {target} kg·m² needs a factor {g}; \
                     expected a factor > 0",
                    links.join(", ")
                ),
            ));
        }
        for l in &links {
            self.scale_inertial(l, 1.0, g)?;
        }
        Ok(())
    }

    /// Edit the attributes of the file's `<payload>` that changed.
    pub(super) fn payload(
        &mut self,
        base: &PayloadSpec,
        up: &PayloadSpec,
        upj: &Value,
    ) -> Result<(), UrdfError> {
        let node = self.child(self.fd, "payload");
        let v = value_at(upj, &[Seg::Key("payload".into())]);
        let (Some(node), Ok(old)) = (node, payload_attrs(base)) else {
            return Err(self.cannot(node, "payload", v, "the file's <payload> is unusable"));
        };
        let new = payload_attrs(up).map_err(|p| self.cannot(Some(node), "payload.mass", v, p))?;
        for ((attr, x), (_, y)) in new.iter().zip(old) {
            if *x != y {
                self.set(node, attr, number(*x));
            }
        }
        Ok(())
    }
}
