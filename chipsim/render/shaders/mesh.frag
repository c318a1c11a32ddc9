#version 120
// Two-sided headlight shading with an ambient term, as the sprites (ambient 0.35).
uniform float u_gamma;
uniform int u_flat;           // 1: the exact colour (flat shading)
varying vec4 v_color;
varying vec3 v_normal;

void main() {
    vec3 n = normalize(v_normal);
    float diffuse = abs(n.z);                 // light from the eye, both sides lit
    vec3 light = normalize(vec3(0.35, 0.45, 1.0));
    float key = abs(dot(n, light));
    float shade = u_flat == 1 ? 1.0 : 0.35 + 0.40 * diffuse + 0.25 * key;
    vec3 c = clamp(v_color.rgb * shade, 0.0, 1.0);
    gl_FragColor = vec4(pow(c, vec3(1.0 / u_gamma)), v_color.a);
}
