#version 330 core
// Track surface (mode 0: loop, u along the centreline, v lateral; kerbs past the half width),
// infinite plane (mode 1: u = x, v = y) and the ground under a loop (mode 2). Grid lines are
// anti-aliased with screen-space derivatives and fade before they alias; distance fog blends
// into the sky's horizon colour.
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
uniform int u_mode;
uniform float u_half_width_m;
uniform vec3 u_eye_m;
uniform vec3 u_light_dir;      // unit, towards the light
uniform float u_fog_distance_m;
uniform samplerCube u_sky;
out vec4 o_color;

// 1 on a line of the grid with this spacing (width in pixels), 0 away from it.
float grid_line(float coord, float spacing, float width_px) {
  float c = coord / spacing;
  float fw = max(fwidth(c), 1e-6);
  float dist_px = abs(fract(c - 0.5) - 0.5) / fw;
  float line = 1.0 - clamp(dist_px - 0.5 * width_px + 0.5, 0.0, 1.0);
  return line * (1.0 - smoothstep(0.15, 0.45, fw));
}

void main() {
  vec3 n = normalize(v_normal);
  vec3 base;
  if (u_mode == 0) {
    float v_abs = abs(v_uv.y);
    base = vec3(0.17, 0.16, 0.21);
    base = mix(base, vec3(0.33, 0.32, 0.40), max(grid_line(v_uv.x, 5.0, 1.2), grid_line(v_uv.y, 1.0, 1.0)));
    base = mix(base, vec3(0.85, 0.85, 0.90), grid_line(v_uv.x, 25.0, 2.0));
    float centre_dash = step(0.5, fract(v_uv.x / 4.0)) * (1.0 - smoothstep(0.06, 0.10, v_abs));
    base = mix(base, vec3(0.95, 0.85, 0.30), centre_dash);
    if (v_abs > u_half_width_m) {
      float stripe = step(0.5, fract(v_uv.x / 4.0));
      base = mix(vec3(0.85, 0.12, 0.18), vec3(0.92, 0.92, 0.92), stripe);
    }
    base = mix(base, vec3(0.10, 0.95, 1.0), 1.0 - smoothstep(0.04, 0.10, abs(v_abs - u_half_width_m)));
  } else if (u_mode == 1) {
    base = vec3(0.13, 0.11, 0.18);
    base = mix(base, vec3(0.26, 0.24, 0.33), grid_line(v_uv.x, 1.0, 1.0));
    base = mix(base, vec3(0.26, 0.24, 0.33), grid_line(v_uv.y, 1.0, 1.0));
    base = mix(base, vec3(0.55, 0.55, 0.65), max(grid_line(v_uv.x, 5.0, 1.5), grid_line(v_uv.y, 5.0, 1.5)));
    base = mix(base, vec3(0.10, 0.90, 1.00), max(grid_line(v_uv.x, 25.0, 2.0), grid_line(v_uv.y, 25.0, 2.0)));
  } else {
    base = vec3(0.05, 0.02, 0.08);
    base = mix(base, vec3(0.95, 0.15, 0.75), max(grid_line(v_uv.x, 10.0, 1.5), grid_line(v_uv.y, 10.0, 1.5)));
  }
  float diffuse = max(dot(n, u_light_dir), 0.0);
  vec3 col = base * (0.40 + 0.75 * diffuse);
  vec3 to_frag = v_world - u_eye_m;
  float fog = 1.0 - exp(-length(to_frag) / u_fog_distance_m);
  vec3 horizon_dir = vec3(to_frag.xy, 0.02 * length(to_frag.xy) + 1e-3);
  col = mix(col, texture(u_sky, horizon_dir).rgb, fog);
  o_color = vec4(col, 1.0);
}
