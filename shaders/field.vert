#version 330 core
// A quad covering the field grid, from gl_VertexID (triangle strip of 4), possibly turned
// (the world view of a slope). u_corner: its corners in pixels (y down), the grid's bottom
// left, bottom right, top left, top right; u_screen: frame size in pixels.
uniform vec2 u_corner[4];
uniform vec2 u_screen;
out vec2 v_uv;
void main() {
  vec2 c = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));  // (0,0) (1,0) (0,1) (1,1)
  vec2 px = u_corner[gl_VertexID];
  v_uv = c;  // v = 0 at the bottom row of the grid (j = 0)
  gl_Position = vec4(2.0 * px.x / u_screen.x - 1.0, 1.0 - 2.0 * px.y / u_screen.y, 0.0, 1.0);
}
