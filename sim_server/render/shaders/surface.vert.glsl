#version 330 core
// Track surface and ground: world positions, normals and track coordinates (u, v) in metres.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in float a_bump_m;
uniform mat4 u_view_proj;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out float v_bump_m;
void main() {
  v_world = a_position;
  v_normal = a_normal;
  v_uv = a_uv;
  v_bump_m = a_bump_m;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
