//! OpenSim XML fragments for the small hand-built models of the import tests.

/// A `<TransformAxis>` of a `CustomJoint`'s SpatialTransform.
pub fn axis(name: &str, coordinate: &str, axis: &str, function: &str) -> String {
    format!(
        "<TransformAxis name=\"{name}\"><coordinates>{coordinate}</coordinates><axis>{axis}</axis>\
         {function}</TransformAxis>"
    )
}

/// A constant function.
pub fn constant(v: f64) -> String {
    format!("<Constant name=\"function\"><value>{v}</value></Constant>")
}

/// The knee's six transform axes: rotation about z by the coordinate `knee_angle`, and a constant
/// translation (0, -0.4, 0) m, so the knee lies 0.4 m below the hip.
pub fn knee_axes() -> String {
    [
        axis(
            "rotation1",
            "knee_angle",
            "0 0 1",
            "<LinearFunction name=\"function\"><coefficients>1 0</coefficients></LinearFunction>",
        ),
        axis("rotation2", "", "0 1 0", &constant(0.0)),
        axis("rotation3", "", "1 0 0", &constant(0.0)),
        axis("translation1", "", "1 0 0", &constant(0.0)),
        axis("translation2", "", "0 1 0", &constant(-0.4)),
        axis("translation3", "", "0 0 1", &constant(0.0)),
    ]
    .concat()
}

/// The ground-pelvis weld and the hip pin joint (femur on the pelvis, hip centre at
/// (-0.07, -0.07, 0.08) m in the pelvis) of the small models, one XML line each.
pub const GROUND_AND_HIP: &str = "\
<WeldJoint name=\"ground_pelvis\"><socket_parent_frame>ground</socket_parent_frame><socket_child_frame>pelvis</socket_child_frame></WeldJoint>
<PinJoint name=\"hip\"><socket_parent_frame>pelvis_offset</socket_parent_frame><socket_child_frame>/bodyset/femur</socket_child_frame>
<coordinates><Coordinate name=\"hip_flexion\"/></coordinates>
<frames><PhysicalOffsetFrame name=\"pelvis_offset\"><socket_parent>/bodyset/pelvis</socket_parent><translation>-0.07 -0.07 0.08</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>
</PinJoint>";
