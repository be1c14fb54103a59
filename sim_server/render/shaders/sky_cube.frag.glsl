#version 330 core
// Procedural synthwave sky for one cube-map face: red/orange glow and a striped sun around
// u_sun_dir, deep blue/violet away from it, hashed stars and fbm clouds. World frame z up.
in vec2 v_ndc;
uniform mat3 u_face;            // face texel (x, y, 1) -> world direction
uniform vec3 u_sun_dir;         // unit
uniform float u_sun_radius;     // angular radius of the disc, rad
uniform float u_star_density;   // 0 (none) .. 1
uniform float u_cloud_cover;    // 0 (clear) .. 1
uniform float u_seed;           // shifts the star and cloud patterns
out vec4 o_color;

float hash13(vec3 p) {
  p = fract(p * 0.1031 + u_seed * 0.0137);
  p += dot(p, p.zyx + 31.32);
  return fract((p.x + p.y) * p.z);
}
float hash12(vec2 p) {
  vec3 q = fract(vec3(p.xyx) * 0.1031 + u_seed * 0.0191);
  q += dot(q, q.yzx + 33.33);
  return fract((q.x + q.y) * q.z);
}
float value_noise(vec2 p) {
  vec2 i = floor(p);
  vec2 f = fract(p);
  vec2 w = f * f * (3.0 - 2.0 * f);
  float a = hash12(i), b = hash12(i + vec2(1, 0)), c = hash12(i + vec2(0, 1)), d = hash12(i + vec2(1, 1));
  return mix(mix(a, b, w.x), mix(c, d, w.x), w.y);
}
float fbm(vec2 p) {
  float sum = 0.0, amp = 0.5;
  for (int i = 0; i < 5; ++i) {
    sum += amp * value_noise(p);
    p = p * 2.03 + vec2(17.1, 9.7);
    amp *= 0.5;
  }
  return sum;
}

void main() {
  vec3 d = normalize(u_face * vec3(v_ndc, 1.0));
  float elevation = d.z;
  float cos_sun = clamp(dot(d, u_sun_dir), -1.0, 1.0);
  float angle = acos(cos_sun);

  // Base gradient, away from the sun: violet horizon, blue middle, deep indigo zenith.
  vec3 horizon = vec3(0.42, 0.10, 0.52);
  vec3 middle = vec3(0.13, 0.06, 0.40);
  vec3 zenith = vec3(0.03, 0.02, 0.16);
  float h = clamp(elevation, 0.0, 1.0);
  vec3 col = mix(horizon, middle, smoothstep(0.0, 0.30, h));
  col = mix(col, zenith, smoothstep(0.30, 0.95, h));

  // Red/orange around the sun: a wide red glow and a tighter orange one.
  float glow_wide = exp(-angle * angle / (2.0 * 0.55 * 0.55));
  float glow_core = exp(-angle * angle / (2.0 * 0.22 * 0.22));
  col = mix(col, vec3(0.95, 0.18, 0.22), 0.85 * glow_wide);
  col = mix(col, vec3(1.00, 0.50, 0.15), 0.90 * glow_core);

  // Stars: one candidate per cell of a 3D grid on the unit sphere, fading near the horizon
  // and the sun.
  vec3 cell_p = d * 90.0;
  vec3 cell = floor(cell_p);
  float star_h = hash13(cell);
  if (star_h > 1.0 - 0.035 * u_star_density) {
    vec3 centre = cell + 0.5 + 0.3 * (vec3(hash13(cell + 7.1), hash13(cell + 3.3), hash13(cell + 5.9)) - 0.5);
    float r = length(cell_p - centre);
    float star = (1.0 - smoothstep(0.05, 0.22, r)) * (0.5 + 0.5 * hash13(cell + 11.0));
    star *= smoothstep(0.05, 0.25, elevation) * (1.0 - glow_wide);
    col += vec3(0.9, 0.9, 1.0) * star;
  }

  // Clouds: fbm on a plane above the camera, a band near the horizon, lit pink by the sun.
  if (elevation > 0.0 && u_cloud_cover > 0.0) {
    vec2 q = d.xy / (elevation + 0.12) * 1.6;
    float n = fbm(q + vec2(3.7, 1.3));
    float threshold = mix(0.85, 0.40, u_cloud_cover);
    float cloud = smoothstep(threshold, threshold + 0.18, n);
    cloud *= smoothstep(0.01, 0.08, elevation) * (1.0 - smoothstep(0.35, 0.75, elevation));
    vec3 cloud_col = mix(vec3(0.22, 0.07, 0.34), vec3(1.0, 0.42, 0.38), glow_wide);
    col = mix(col, cloud_col, 0.75 * cloud);
  }

  // The sun: a yellow-to-pink disc, cut by horizontal stripes in its lower half.
  if (angle < u_sun_radius * 1.02) {
    float rel = (elevation - u_sun_dir.z) / u_sun_radius;  // -1 bottom .. 1 top
    vec3 sun = mix(vec3(1.0, 0.25, 0.45), vec3(1.0, 0.92, 0.35), clamp(rel * 0.5 + 0.5, 0.0, 1.0));
    float band = rel < -0.05 ? step(0.35 + 0.25 * (-rel), fract(rel * 5.0)) : 0.0;
    float disc = 1.0 - smoothstep(u_sun_radius * 0.97, u_sun_radius * 1.02, angle);
    col = mix(col, sun, disc * (1.0 - band));
  }

  // Below the horizon: fade to a dark violet.
  if (elevation < 0.0) col = mix(col, vec3(0.04, 0.01, 0.07), smoothstep(0.0, 0.25, -elevation));
  o_color = vec4(col, 1.0);
}
