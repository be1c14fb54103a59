#version 330 core
// Samples the sky cube map in the view direction of each pixel (drawn behind everything).
in vec2 v_ndc;
uniform mat4 u_inv_rotation_projection;  // inverse of projection * view rotation
uniform samplerCube u_sky;
out vec4 o_color;
void main() {
  vec4 p = u_inv_rotation_projection * vec4(v_ndc, 1.0, 1.0);
  o_color = vec4(texture(u_sky, p.xyz / p.w).rgb, 1.0);
}
