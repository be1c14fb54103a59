#version 330 core
// Fullscreen triangle from gl_VertexID (draw 3 vertices, no attributes) on the far plane
// (depth 1, drawn last with GL_LEQUAL so only uncovered pixels shade); v_ndc in [-1, 1].
out vec2 v_ndc;
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  v_ndc = p;
  gl_Position = vec4(p, 1.0, 1.0);
}
