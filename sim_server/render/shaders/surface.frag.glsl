#version 330 core
// Track surface (mode 0: loop, u along the centreline, v lateral; kerbs for 1 m past the half
// width, then the shoulders), infinite plane (mode 1: u = x, v = y) and the world around a loop
// (mode 2: embankment ramps where the normal tilts, flat green ground elsewhere). White lines
// across the road every 25 m are distance marks; the chequer at u = 0 is the start. Grid lines are
// anti-aliased with screen-space derivatives (taken once per pixel) and fade before they
// alias. On the loop, bumps are tinted amber by height with 2 cm contours, and 0.5 m height
// contours of world z make banks readable; distance fog blends into the sky's horizon colour, computed as in sky_cube.frag
// with exp((cos a - 1) / s^2) ~ exp(-a^2 / (2 s^2)) (cheaper than a cube-map fetch).
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in float v_bump_m;             // bump height above the unbumped surface, m
uniform int u_mode;
uniform float u_half_width_m;
uniform vec3 u_eye_m;
uniform vec3 u_light_dir;      // unit, towards the light
uniform float u_fog_distance_m;
uniform vec2 u_sun_dir_xy;     // unit, horizontal direction of the sky's sun
out vec4 o_color;

// 1 on a line of the grid with this spacing (m), 0 away from it; fw = fwidth(coord) in m/px.
// Where lines get thinner than a pixel apart it fades to their average coverage (no moire).
float grid_line(float coord, float fw, float spacing, float width_px) {
  float c = coord / spacing;
  float fwc = max(fw / spacing, 1e-6);
  float dist_px = abs(fract(c - 0.5) - 0.5) / fwc;
  float line = 1.0 - clamp(dist_px - 0.5 * width_px + 0.5, 0.0, 1.0);
  return mix(line, min(width_px * fwc, 1.0), smoothstep(0.15, 0.45, fwc));
}

void main() {
  vec3 n = normalize(v_normal);
  vec2 fw = fwidth(v_uv);
  vec3 base;
  if (u_mode == 0) {
    float v_abs = abs(v_uv.y);
    base = vec3(0.17, 0.16, 0.21);
    base = mix(base, vec3(0.33, 0.32, 0.40),
               max(grid_line(v_uv.x, fw.x, 5.0, 1.2), grid_line(v_uv.y, fw.y, 1.0, 1.0)));
    base = mix(base, vec3(0.85, 0.85, 0.90), grid_line(v_uv.x, fw.x, 25.0, 2.0));
    float centre_dash = step(0.5, fract(v_uv.x / 4.0)) * (1.0 - smoothstep(0.06, 0.10, v_abs));
    base = mix(base, vec3(0.95, 0.85, 0.30), centre_dash);
    // The white lines across the road are distance marks every 25 m of u; the start / finish
    // line (u = 0) is a 1.2 m black and white chequer across the drivable width.
    if (v_uv.x < 1.2 && v_abs <= u_half_width_m) {
      float cell = mod(floor(v_uv.x / 0.6) + floor((v_uv.y + 60.0) / 0.6), 2.0);
      base = mix(vec3(0.04, 0.04, 0.05), vec3(0.95, 0.95, 0.95), cell);
    }
    if (v_abs > u_half_width_m + 1.0) {
      // Shoulder: paved run-off, sandy and unlined, so the drivable width reads at a glance.
      base = vec3(0.46, 0.38, 0.28);
      base = mix(base, vec3(0.56, 0.47, 0.35), grid_line(v_uv.x, fw.x, 5.0, 1.0));
    } else if (v_abs > u_half_width_m) {
      float stripe = step(0.5, fract(v_uv.x / 4.0));
      base = mix(vec3(0.85, 0.12, 0.18), vec3(0.92, 0.92, 0.92), stripe);
    }
    base = mix(base, vec3(0.10, 0.95, 1.0), 1.0 - smoothstep(0.04, 0.10, abs(v_abs - u_half_width_m)));
    float bump = clamp(v_bump_m / 0.10, 0.0, 1.0);
    base = mix(base, vec3(1.0, 0.62, 0.15), 0.55 * bump);
    if (v_bump_m > 0.002) base = mix(base, vec3(1.0, 0.85, 0.45), grid_line(v_bump_m, fwidth(v_bump_m), 0.02, 1.0));
    float z = v_world.z + 0.25;  // flat track (z = 0) sits between contours
    base = mix(base, vec3(0.55, 0.35, 0.95), 0.6 * grid_line(z, fwidth(z), 0.5, 1.0));
  } else if (u_mode == 1) {
    base = vec3(0.13, 0.11, 0.18);
    base = mix(base, vec3(0.26, 0.24, 0.33), max(grid_line(v_uv.x, fw.x, 1.0, 1.0), grid_line(v_uv.y, fw.y, 1.0, 1.0)));
    base = mix(base, vec3(0.55, 0.55, 0.65), max(grid_line(v_uv.x, fw.x, 5.0, 1.5), grid_line(v_uv.y, fw.y, 5.0, 1.5)));
    base = mix(base, vec3(0.10, 0.90, 1.00), max(grid_line(v_uv.x, fw.x, 25.0, 2.0), grid_line(v_uv.y, fw.y, 25.0, 2.0)));
  } else if (n.z < 0.999) {
    // Embankment ramp (fill or cut) between the road edge and the ground: earth, 0.5 m contours.
    base = vec3(0.30, 0.22, 0.12);
    base = mix(base, vec3(0.55, 0.42, 0.22), grid_line(v_world.z + 0.25, fwidth(v_world.z), 0.5, 1.2));
  } else {
    base = vec3(0.07, 0.16, 0.08);
    base = mix(base, vec3(0.95, 0.15, 0.75), max(grid_line(v_uv.x, fw.x, 10.0, 1.5), grid_line(v_uv.y, fw.y, 10.0, 1.5)));
  }
  float diffuse = max(dot(n, u_light_dir), 0.0);
  vec3 col = base * (0.40 + 0.75 * diffuse);
  vec3 to_frag = v_world - u_eye_m;
  float dist = length(to_frag);
  float fog = 1.0 - exp(-max(dist - 60.0, 0.0) / u_fog_distance_m);  // clear within 60 m
  float cos_sun = dot(to_frag.xy, u_sun_dir_xy) / max(length(to_frag.xy), 1e-6);
  float glow_wide = exp((cos_sun - 1.0) / (0.55 * 0.55));
  float glow_core = exp((cos_sun - 1.0) / (0.22 * 0.22));
  vec3 fog_col = mix(vec3(0.42, 0.10, 0.52), vec3(0.95, 0.18, 0.22), 0.85 * glow_wide);
  fog_col = mix(fog_col, vec3(1.00, 0.50, 0.15), 0.90 * glow_core);
  o_color = vec4(mix(col, fog_col, fog), 1.0);
}
