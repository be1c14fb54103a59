#version 330 core
// Lit flat colour for debug solids; optional dark sectors around the local y axis. Stripes < 0
// marks a flat unlit gauge or marker: its colour is exactly the legend's.
in vec3 v_normal;
in vec3 v_local;
in vec4 v_color;
in float v_stripes;
uniform vec3 u_light_dir;  // unit, towards the light
out vec4 o_color;
void main() {
  if (v_stripes < 0.0) {
    o_color = v_color;
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 col = v_color.rgb;
  if (v_stripes > 0.0) {
    float sector = fract(atan(v_local.z, v_local.x) / 6.28318530718 * v_stripes);
    col *= mix(0.45, 1.0, step(0.5, sector));
  }
  float diffuse = max(dot(n, u_light_dir), 0.0);
  o_color = vec4(col * (0.45 + 0.65 * diffuse), v_color.a);
}
