//! A machine's own URDF with drives declared on its prismatic joints (issue 11):
//! `urdf/machine_3axis.urdf` loads with three drives whose tables are the joints' child links
//! (with what is fixed to them), frames on the joint axes; bad declarations are located errors.

use feeddrive::urdf::{load_machine, load_machine_from_str, UrdfOptions};
use nalgebra::{Point3, Vector3};
use std::path::Path;

fn machine_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf")
}

fn text() -> String {
    std::fs::read_to_string(machine_path()).unwrap()
}

fn load_text(t: &str) -> Result<feeddrive::urdf::Machine, String> {
    load_machine_from_str(
        t,
        Path::new("machine.urdf"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf").as_path(),
        &UrdfOptions::default(),
    )
    .map_err(|e| e.to_string())
}

#[test]
fn the_three_axis_machine_has_three_drives_on_its_joints() {
    let m = load_machine(machine_path(), &UrdfOptions::default()).unwrap();
    let names: Vec<&str> = m.drives.iter().map(|d| d.joint.as_str()).collect();
    assert_eq!(names, ["x_axis", "y_axis", "z_axis"]);
    // tables: the child link's body (URDF inertials summed: the workpiece is clamped to the Y
    // table; the spindle turns on its own joint, so it is no part of the Z table)
    for (j, mass, parent, child) in [
        ("x_axis", 30.0, "bed", "x_saddle"),
        ("y_axis", 30.0, "x_saddle", "y_table"),
        ("z_axis", 15.0, "column", "z_slide"),
    ] {
        let d = m.drive(j).unwrap();
        assert_eq!(
            (d.parent_link.as_str(), d.child_link.as_str()),
            (parent, child)
        );
        let model = &d.drive.model;
        assert!(
            (model.table.mass.mass - mass).abs() < 1e-9,
            "{j}: {}",
            model.table.mass.mass
        );
        // joint value 0 is the middle of the 0.6 m screw; the limits are the travel
        assert!((d.table_position(0.0) - 0.3).abs() < 1e-12);
        assert!((d.joint_value(d.table_position(0.037)) - 0.037).abs() < 1e-15);
        let (lo, hi) = d.limits;
        assert!((model.table.travel.0 - d.table_position(lo)).abs() < 1e-12);
        assert!((model.table.travel.1 - d.table_position(hi)).abs() < 1e-12);
        // the drive frame's x axis is the joint axis; the nut centre at x_t lies on the
        // joint's origin + q·axis (in the parent link's frame)
        let j_urdf = m.robot.joints.iter().find(|x| x.name == j).unwrap();
        let axis = Vector3::from(j_urdf.axis.xyz.0);
        let origin = Vector3::from(j_urdf.origin.xyz.0);
        assert!((d.frame_in_parent.rotation * Vector3::x() - axis).norm() < 1e-12);
        let q = 0.05;
        let nut = d.frame_in_parent * Point3::new(d.table_position(q), 0.0, 0.0);
        assert!(
            (nut.coords - (origin + q * axis)).norm() < 1e-12,
            "{j}: {nut:?}"
        );
    }
    // the workpiece moves the Y table's centre of mass up (0.085 m above the Y table frame)
    let y = &m.drive("y_axis").unwrap().drive.model.table.mass;
    let want_z = (20.0 * 0.04 + 10.0 * 0.085) / 30.0;
    // the Y table frame is the child frame turned x → y: its z axis stays up
    assert!((y.com.z - want_z).abs() < 1e-9, "{:?}", y.com);
}

/// Replace the first `from` after `anchor` by `to` in the machine text.
fn edit(anchor: &str, from: &str, to: &str) -> String {
    let t = text();
    let a = t.find(anchor).unwrap();
    let b = a + t[a..].find(from).unwrap();
    format!("{}{}{}", &t[..b], to, &t[b + from.len()..])
}

#[test]
fn bad_drive_declarations_are_located_errors() {
    let cases = [
        (
            edit("<feed_drive joint=\"x_axis\"", "x_axis", "x_axes"),
            vec!["x_axes", "prismatic joint", "x_axis"],
        ),
        (
            edit("<feed_drive joint=\"z_axis\"", "z_axis", "spindle_axis"),
            vec!["spindle_axis", "continuous", "expected prismatic"],
        ),
        (
            // limits beyond the screw: ±0.28 m on a 0.6 m screw with a 60 mm nut
            edit(
                "name=\"x_axis\"",
                "lower=\"-0.1\" upper=\"0.1\"",
                "lower=\"-0.28\" upper=\"0.28\"",
            ),
            vec!["x_axis", "[-0.28, 0.28]", "[0.0200, 0.5800]", "0.6 m screw"],
        ),
        (
            edit(
                "<feed_drive joint=\"y_axis\"",
                "<screw ",
                "<screw link=\"s\" ",
            ),
            vec!["<screw>", "`link`", "generates"],
        ),
        (
            edit(
                "<feed_drive joint=\"y_axis\"",
                "axial_damping_ns_per_m=\"50\"/>",
                "axial_damping_ns_per_m=\"50\"><carriage link=\"y_table\"/></guideway>",
            ),
            vec!["<carriage>", "generates its four carriages"],
        ),
        (
            edit(
                "<feed_drive joint=\"z_axis\"",
                "joint=\"z_axis\"",
                "joint=\"z_axis\" lead=\"1\"",
            ),
            vec!["unknown attribute `lead`"],
        ),
    ];
    for (t, want) in cases {
        let e = load_text(&t).expect_err("should fail");
        eprintln!("{e}");
        assert!(e.starts_with("machine.urdf:"), "{e}");
        for w in want {
            assert!(e.contains(w), "`{w}` not in: {e}");
        }
    }
    // a parameter error inside <feed_drive> names the machine file's line
    let t = edit(
        "<feed_drive joint=\"z_axis\"",
        "lead_m=\"0.020\"",
        "lead_m=\"-0.020\"",
    );
    let line = t[..t.find("lead_m=\"-0.020\"").unwrap()]
        .matches('\n')
        .count()
        + 1;
    let e = load_text(&t).expect_err("negative lead");
    eprintln!("{e}");
    assert!(
        e.starts_with(&format!("machine.urdf:{line}:")),
        "line {line}: {e}"
    );
    assert!(e.contains("lead_m"), "{e}");
}
