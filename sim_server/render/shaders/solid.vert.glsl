#version 330 core
// Instanced debug solids (boxes, cylinders, spheres): per-instance model matrix, colour and
// stripe count (stripes > 0 shades sectors around the local y axis, e.g. a rolling wheel).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 i_model0;
layout(location = 3) in vec4 i_model1;
layout(location = 4) in vec4 i_model2;
layout(location = 5) in vec4 i_model3;
layout(location = 6) in vec4 i_color;
layout(location = 7) in float i_stripes;
uniform mat4 u_view_proj;
out vec3 v_normal;
out vec3 v_local;
out vec4 v_color;
out float v_stripes;
void main() {
  mat4 model = mat4(i_model0, i_model1, i_model2, i_model3);
  v_normal = transpose(inverse(mat3(model))) * a_normal;
  v_local = a_position;
  v_color = i_color;
  v_stripes = i_stripes;
  gl_Position = u_view_proj * model * vec4(a_position, 1.0);
}
