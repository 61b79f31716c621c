#version 330 core
// Multiplied onto the ground (blend DST_COLOR, ZERO): the factor that turns
// the ground's output colour into the shadowed one, so overlapping blobs
// compose as a product. Per blob instead of a loop over all blobs for every
// ground pixel: llvmpipe pays per shaded fragment. Constants as ground.frag.
in vec3 v_world;
in vec4 v_blob;
uniform vec3 u_center;
out vec4 frag_color;
void main() {
  float d = length(v_world.xz - v_blob.xy) / v_blob.z;
  float shade = 1.0 - v_blob.w * exp(-2.5 * d * d);
  float fade = clamp(1.0 - length(v_world.xz - u_center.xz) / 25.0, 0.0, 1.0);
  vec3 base = vec3(0.60, 0.62, 0.65);
  vec3 sky = vec3(0.78, 0.80, 0.83);
  vec3 lit = mix(sky, base, fade), shaded = mix(sky, base * shade, fade);
  frag_color = vec4(pow(shaded / lit, vec3(1.0 / 2.2)), 1.0);
}
