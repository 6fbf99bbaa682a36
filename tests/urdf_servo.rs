//! The `<servo>` element of the model file: what the default drive holds, and bad input gets a
//! typed error naming the file:line:col, the attribute, the value and what was expected (the
//! style of `tests/urdf_errors.rs`, one case per test).

use feeddrive::linear::{LinearDrive, LinearOptions};
use feeddrive::model::{samples, ModelError, PositionFeedback};
use feeddrive::urdf::{self, UrdfDrive, UrdfError, UrdfOptions};
use std::path::Path;

fn original() -> String {
    std::fs::read_to_string(samples::default_drive_path()).unwrap()
}

fn load(text: &str) -> Result<UrdfDrive, UrdfError> {
    let dir = samples::default_drive_path()
        .parent()
        .unwrap()
        .to_path_buf();
    urdf::load_from_str(text, Path::new("bad.urdf"), &dir, &UrdfOptions::default())
}

/// Replace the only occurrence of `from` by `to`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` should occur once");
    text.replacen(from, to, 1)
}

/// `bad.urdf:<line>:` of the first occurrence of `needle`.
fn at(text: &str, needle: &str) -> String {
    let i = text.find(needle).unwrap();
    format!("bad.urdf:{}:", text[..i].matches('\n').count() + 1)
}

fn load_err(text: &str) -> UrdfError {
    match load(text) {
        Ok(_) => panic!("the bad file was accepted"),
        Err(e) => e,
    }
}

fn assert_says(e: &dyn std::fmt::Display, needles: &[&str]) {
    let m = e.to_string();
    eprintln!("{m}");
    for n in needles {
        assert!(m.contains(n), "the message\n  {m}\nlacks {n:?}");
    }
}

#[test]
fn default_drive_has_the_servo_of_its_file() {
    let s = samples::default_drive().servo.expect("a <servo> element");
    assert_eq!(s.position_gain, 50.0);
    assert_eq!(s.velocity_gain, 0.17);
    assert_eq!(s.velocity_integral_time, Some(0.01));
    assert_eq!(s.current_bandwidth_hz, 1000.0);
    assert_eq!(s.torque_limit, 7.0);
    assert_eq!(s.sample_time, 125e-6);
    assert_eq!(s.velocity_feedforward, 0.0);
    assert_eq!(s.position_feedback, PositionFeedback::MotorEncoder);
}

#[test]
fn the_servo_leaves_the_linear_open_loop_model_alone() {
    // the linear path is the open-loop mechanics: the same modes with and without a servo
    let with = samples::default_drive();
    let mut without = with.clone();
    without.servo = None;
    let hz = |m| {
        LinearDrive::new(m, &LinearOptions::default())
            .unwrap()
            .at(0.2)
            .unwrap()
            .undamped_hz()
            .unwrap()
    };
    assert_eq!(hz(&with), hz(&without));
}

#[test]
fn no_servo_element_is_no_servo() {
    let o = original();
    let i = o.find("<servo ").unwrap();
    let j = i + o[i..].find("/>").unwrap() + 2;
    let t = format!("{}{}", &o[..i], &o[j..]);
    assert!(load(&t).unwrap().model.servo.is_none());
}

#[test]
fn proportional_velocity_loop() {
    let t = edit(
        &original(),
        r#"velocity_integral_time_s="0.01""#,
        r#"velocity_integral_time_s="none""#,
    );
    let s = load(&t).unwrap().model.servo.unwrap();
    assert_eq!(s.velocity_integral_time, None);
}

#[test]
fn linear_scale_feedback() {
    let t = edit(
        &original(),
        r#"position_feedback="motor-encoder""#,
        r#"position_feedback="linear-scale""#,
    );
    let s = load(&t).unwrap().model.servo.unwrap();
    assert_eq!(s.position_feedback, PositionFeedback::LinearScale);
}

#[test]
fn missing_servo_attribute() {
    let t = edit(&original(), r#" torque_limit_nm="7""#, "");
    let e = load_err(&t);
    assert!(matches!(e, UrdfError::MissingAttribute { .. }), "{e:?}");
    assert_says(
        &e,
        &[
            &at(&t, "<servo "),
            "<servo> has no attribute `torque_limit_nm`",
            "expected a finite number > 0",
        ],
    );
}

#[test]
fn negative_servo_gain() {
    let t = edit(
        &original(),
        r#"position_gain_per_s="50""#,
        r#"position_gain_per_s="-50""#,
    );
    let e = load_err(&t);
    assert!(matches!(e, UrdfError::BadValue { .. }), "{e:?}");
    assert_says(
        &e,
        &[
            &at(&t, "<servo "),
            "<servo> attribute `position_gain_per_s`",
            "\"-50\"",
            "expected a finite number > 0",
        ],
    );
}

#[test]
fn integral_time_neither_a_time_nor_none() {
    for bad in ["0", "-0.01", "off", "NaN"] {
        let t = edit(
            &original(),
            r#"velocity_integral_time_s="0.01""#,
            &format!("velocity_integral_time_s=\"{bad}\""),
        );
        let e = load_err(&t);
        assert!(matches!(e, UrdfError::BadValue { .. }), "{e:?}");
        assert_says(
            &e,
            &[
                &at(&t, "velocity_integral_time_s=\""),
                "<servo> attribute `velocity_integral_time_s`",
                &format!("\"{bad}\""),
                "expected a finite number > 0 or `none`",
            ],
        );
    }
}

#[test]
fn unknown_position_feedback() {
    let t = edit(
        &original(),
        r#"position_feedback="motor-encoder""#,
        r#"position_feedback="encoder""#,
    );
    let e = load_err(&t);
    assert!(matches!(e, UrdfError::BadValue { .. }), "{e:?}");
    assert_says(
        &e,
        &[
            "<servo> attribute `position_feedback`",
            "\"encoder\"",
            "expected `motor-encoder` (semi-closed loop) or `linear-scale` (closed loop)",
        ],
    );
}

#[test]
fn feedforward_outside_zero_to_one() {
    let t = edit(
        &original(),
        r#"velocity_feedforward="0""#,
        r#"velocity_feedforward="1.2""#,
    );
    assert_says(
        &load_err(&t),
        &[
            "<servo> attribute `velocity_feedforward`",
            "\"1.2\"",
            "expected a finite number in [0, 1]",
        ],
    );
}

#[test]
fn misspelt_servo_attribute() {
    let t = edit(
        &original(),
        r#"sample_time_s="125e-6""#,
        r#"sample_time_ms="0.125""#,
    );
    let e = load_err(&t);
    assert!(matches!(e, UrdfError::UnknownAttribute { .. }), "{e:?}");
    assert_says(&e, &["<servo>", "`sample_time_ms`", "sample_time_s"]);
}

#[test]
fn position_loop_too_fast_for_its_sample_time() {
    // K_v·T_s = 50 × 0.05 = 2.5 ≥ 2: the sampled loop is unstable
    let t = edit(
        &original(),
        r#"sample_time_s="125e-6""#,
        r#"sample_time_s="0.05""#,
    );
    let e = load_err(&t);
    match &e {
        UrdfError::Model { source, .. } => {
            assert!(
                matches!(source, ModelError::Inconsistent { .. }),
                "{source:?}"
            );
            assert_eq!(
                source.fields(),
                ["servo.position_gain", "servo.sample_time"]
            );
        }
        other => panic!("expected a model error, got {other:?}"),
    }
    assert_says(
        &e,
        &[
            "position_gain_per_s=\"50\"",
            "K_v·T_s < 2",
            &at(&t, "<servo "),
        ],
    );
}
