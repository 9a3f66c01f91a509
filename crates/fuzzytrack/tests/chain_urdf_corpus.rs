//! Malformed URDF input: every case is an error naming the file and the element (never a
//! panic), and truncated or mangled copies of a real file never panic either.

use fuzzytrack::model::urdf::{self, UrdfError, UrdfOptions};

/// A valid two-joint arm; cases edit it.
const GOOD: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
    <dynamics damping="0.1" friction="0.2"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
</robot>
"#;

fn edit(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "the case must edit something: {from}");
    GOOD.replacen(from, to, 1)
}

/// The element path of an element error, or the message of a parse error.
fn fails(text: &str) -> String {
    match urdf::from_str_with(text, "case.urdf", &UrdfOptions::default()) {
        Ok(c) => panic!("accepted a malformed file ({} joints):\n{text}", c.dof()),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("case.urdf: "),
                "the error names the file: {msg}"
            );
            match e {
                UrdfError::Element { element, .. } => format!("{element} | {msg}"),
                UrdfError::Parse { message, .. } => format!("parse | {message}"),
                other => panic!("unexpected {other:?}"),
            }
        }
    }
}

fn expect(text: &str, needle: &str) {
    let got = fails(text);
    assert!(got.contains(needle), "wanted {needle:?} in {got:?}");
}

#[test]
fn the_template_is_valid() {
    let c = urdf::from_str(GOOD).unwrap();
    assert_eq!(c.dof(), 2);
    assert_eq!(c.joint(0).damping, 0.1);
}

#[test]
fn empty_and_non_xml_documents() {
    expect("", "parse | the document is empty");
    expect("  \n\t ", "parse | the document is empty");
    expect("hello, robot", "parse");
    expect("{\"robot\": {}}", "parse");
    expect(&GOOD[..GOOD.len() / 2], "parse");
    expect("<robot name=\"x\"><link name=\"a\"></robot>", "parse");
}

#[test]
fn missing_inertial_on_the_tip_leaves_a_joint_moving_nothing() {
    let t = edit(
        r#"<inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>"#,
        "",
    );
    expect(&t, "/robot/joint[@name='joint2'] | ");
    expect(&t, "singular");
}

#[test]
fn bad_masses() {
    expect(
        &edit(r#"<mass value="0.5"/>"#, r#"<mass value="-0.5"/>"#),
        "/robot/link[@name='link2']/inertial/mass/@value",
    );
    expect(
        &edit(r#"<mass value="0.5"/>"#, r#"<mass value="NaN"/>"#),
        "/robot/link[@name='link2']/inertial/mass/@value",
    );
    expect(
        &edit(r#"<mass value="0.5"/>"#, r#"<mass value="inf"/>"#),
        "/robot/link[@name='link2']/inertial/mass/@value",
    );
    expect(
        &edit(r#"<mass value="0.5"/>"#, r#"<mass value="heavy"/>"#),
        "parse",
    );
}

#[test]
fn bad_inertias() {
    let i2 = r#"ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002""#;
    let at = "/robot/link[@name='link2']/inertial/inertia";
    expect(
        &edit(
            i2,
            r#"ixx="-0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002""#,
        ),
        at,
    );
    let t = edit(
        i2,
        r#"ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.003""#,
    );
    expect(&t, at);
    expect(&t, "triangle inequality");
    expect(
        &edit(
            i2,
            r#"ixx="0.002" ixy="0.01" ixz="0" iyy="0.002" iyz="0" izz="0.002""#,
        ),
        "positive semi-definite",
    );
    expect(
        &edit(
            i2,
            r#"ixx="nan" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002""#,
        ),
        at,
    );
    expect(
        &edit(
            r#"<origin xyz="0.1 0 0"/><mass value="0.5"/>"#,
            r#"<origin xyz="0.1 0 0" rpy="0 NaN 0"/><mass value="0.5"/>"#,
        ),
        "/robot/link[@name='link2']/inertial/origin/@rpy",
    );
}

#[test]
fn bad_axes_and_origins() {
    expect(
        &edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#),
        "/robot/joint[@name='joint2']/axis/@xyz",
    );
    expect(
        &edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 nan 0"/>"#),
        "/robot/joint[@name='joint2']/axis/@xyz",
    );
    expect(
        &edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 1"/>"#),
        "parse",
    );
    expect(
        &edit(
            r#"<origin xyz="0.2 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="0.2 inf 0" rpy="0 0 0"/>"#,
        ),
        "/robot/joint[@name='joint2']/origin/@xyz",
    );
    // The messages quote the three numbers as written.
    let message = |text: &str| {
        urdf::from_str_with(text, "case.urdf", &UrdfOptions::default())
            .unwrap_err()
            .to_string()
    };
    let m = message(&edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#));
    assert!(m.contains("/axis/@xyz = 0 0 0: "), "{m}");
    let m = message(&edit(
        r#"<origin xyz="0.2 0 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="0.2 inf 0" rpy="0 0 0"/>"#,
    ));
    assert!(m.contains("/origin/@xyz = 0.2 inf 0: "), "{m}");
}

#[test]
fn bad_topology() {
    expect(
        &edit(r#"<parent link="link1"/>"#, r#"<parent link="nowhere"/>"#),
        "/robot/joint[@name='joint2']/parent/@link",
    );
    expect(
        &edit(r#"<child link="link2"/>"#, r#"<child link="nowhere"/>"#),
        "/robot/joint[@name='joint2']/child/@link",
    );
    // link1 the child of two joints.
    expect(
        &edit(r#"<child link="link2"/>"#, r#"<child link="link1"/>"#),
        "already the child of joint 'joint1'",
    );
    // A cycle: base → link1 → link2 → link1 is two parents; a cycle cut off from the root:
    let cyc = edit(r#"<parent link="base"/>"#, r#"<parent link="link2"/>"#);
    expect(&cyc, "cycle");
    // Two roots.
    expect(
        &edit(
            r#"<link name="base"/>"#,
            r#"<link name="base"/><link name="stray"/>"#,
        ),
        "several links have no parent",
    );
    expect(
        &edit(
            r#"<link name="base"/>"#,
            r#"<link name="base"/><link name="link1"/>"#,
        ),
        "defined twice",
    );
    expect(
        &edit(r#"<joint name="joint2""#, r#"<joint name="joint1""#),
        "/robot/joint[@name='joint1']",
    );
    expect(r#"<robot name="x"><link name="a"/></robot>"#, "/robot");
    expect(r#"<robot name="x"></robot>"#, "/robot");
}

#[test]
fn unsupported_joints() {
    expect(
        &edit(
            r#"<joint name="joint2" type="revolute">"#,
            r#"<joint name="joint2" type="floating">"#,
        ),
        "/robot/joint[@name='joint2']/@type",
    );
    expect(
        &edit(
            r#"<joint name="joint2" type="revolute">"#,
            r#"<joint name="joint2" type="planar">"#,
        ),
        "not supported",
    );
    expect(
        &edit(
            r#"<joint name="joint2" type="revolute">"#,
            r#"<joint name="joint2" type="hinge">"#,
        ),
        "parse",
    );
    expect(
        &edit(
            r#"<axis xyz="0 1 0"/>"#,
            r#"<axis xyz="0 1 0"/><mimic joint="joint1"/>"#,
        ),
        "/robot/joint[@name='joint2']/mimic",
    );
}

#[test]
fn bad_limits_and_dynamics() {
    expect(
        &edit(
            r#"<limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="link2">"#,
            r#"<limit lower="1" upper="-1" effort="10" velocity="2"/>
  </joint>
  <link name="link2">"#,
        ),
        "/robot/joint[@name='joint2']/limit/@lower",
    );
    expect(
        &edit(r#"damping="0.1""#, r#"damping="-0.1""#),
        "/robot/joint[@name='joint1']/dynamics/@damping",
    );
    expect(
        &edit(r#"friction="0.2""#, r#"friction="NaN""#),
        "/robot/joint[@name='joint1']/dynamics/@friction",
    );
}

#[test]
fn branching_trees_need_a_tip() {
    let branched = edit(
        "</robot>",
        r#"<joint name="side" type="revolute">
    <parent link="link1"/><child link="side_link"/>
    <origin xyz="0 0.1 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="side_link">
    <inertial><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
</robot>"#,
    );
    let got = fails(&branched);
    assert!(
        got.contains("/robot/link[@name='link1']") && got.contains("joint2, side"),
        "{got}"
    );
    assert!(got.contains("UrdfOptions::tip"), "{got}");
    let opts = UrdfOptions {
        tip: Some("link2".into()),
        ..UrdfOptions::default()
    };
    let c = urdf::from_str_with(&branched, "case.urdf", &opts).unwrap();
    assert_eq!(c.dof(), 2);
    assert!(
        c.frame_index("side_link").is_some(),
        "the locked branch is kept as a frame"
    );
    let opts = UrdfOptions {
        tip: Some("side_link".into()),
        ..UrdfOptions::default()
    };
    let c = urdf::from_str_with(&branched, "case.urdf", &opts).unwrap();
    assert_eq!(c.joint(1).name, "side");
    let opts = UrdfOptions {
        tip: Some("hand".into()),
        ..UrdfOptions::default()
    };
    let e = urdf::from_str_with(&branched, "case.urdf", &opts).unwrap_err();
    assert!(e.to_string().contains("hand"), "{e}");
}

#[test]
fn missing_files_name_the_path() {
    let e = urdf::from_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(e, UrdfError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");
}

/// Every prefix of a real file, and copies with one byte replaced, give a result, not a
/// panic.
#[test]
fn truncated_and_mangled_files_never_panic() {
    let text = fuzzytrack::model::builtin::list()
        .iter()
        .find(|b| b.name == "panda")
        .unwrap()
        .text;
    let bytes = text.as_bytes();
    let mut accepted = 0;
    for cut in (0..bytes.len()).step_by(37) {
        let prefix = String::from_utf8_lossy(&bytes[..cut]);
        accepted += usize::from(urdf::from_str(&prefix).is_ok());
    }
    assert_eq!(
        accepted, 0,
        "no strict prefix of the Panda is a complete robot"
    );
    for (k, pos) in (0..bytes.len()).step_by(53).enumerate() {
        let mut b = bytes.to_vec();
        b[pos] = b"<>\"=/ 0-x"[k % 9];
        let _ = urdf::from_str(&String::from_utf8_lossy(&b));
    }
}
