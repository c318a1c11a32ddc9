#version 120
// Shaded triangles (rigid surfaces, symmetry planes) in world space.
attribute vec3 a_position;   // [m]
attribute vec3 a_normal;     // world space, unit length
attribute vec4 a_color;      // normalized uint8 RGBA
uniform mat4 u_modelview;
uniform mat4 u_projection;
varying vec4 v_color;
varying vec3 v_normal;       // eye space

void main() {
    v_color = a_color;
    v_normal = mat3(u_modelview) * a_normal;
    gl_Position = u_projection * (u_modelview * vec4(a_position, 1.0));
}
