#version 330 core
// A screen-aligned quad covering the field grid, from gl_VertexID (triangle strip of 4).
// u_rect: left, top, right, bottom in pixels (y down); u_screen: frame size in pixels.
uniform vec4 u_rect;
uniform vec2 u_screen;
out vec2 v_uv;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));  // (0,0) (1,0) (0,1) (1,1)
  vec2 px = vec2(mix(u_rect.x, u_rect.z, c.x), mix(u_rect.w, u_rect.y, c.y));
  v_uv = c;  // v = 0 at the bottom row of the grid (j = 0)
  gl_Position = vec4(2.0 * px.x / u_screen.x - 1.0, 1.0 - 2.0 * px.y / u_screen.y, 0.0, 1.0);
}
