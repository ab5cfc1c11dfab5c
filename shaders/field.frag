#version 330 core
// Field value -> colour: t = (v - lo) / (hi - lo) clamped to [0, 1], looked up in a
// 256-texel colormap so that t = 0 and t = 1 hit the first and last texel centres exactly.
// NaN (no value at this node) shows u_nan_colour.
uniform sampler2D u_field;
uniform sampler2D u_cmap;
uniform vec2 u_range;
uniform vec4 u_nan_colour;
in vec2 v_uv;
out vec4 o_colour;
void main() {
  float v = texture(u_field, v_uv).r;
  if (isnan(v)) { o_colour = u_nan_colour; return; }
  float t = clamp((v - u_range.x) / (u_range.y - u_range.x), 0.0, 1.0);
  o_colour = vec4(texture(u_cmap, vec2((t * 255.0 + 0.5) / 256.0, 0.5)).rgb, 1.0);
}
