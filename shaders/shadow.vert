#version 330 core
// One soft blob shadow: a ground quad around the blob's centre.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_blob;  // centre x, z, radius (m), strength
uniform mat4 u_view_proj;
out vec3 v_world;
out vec4 v_blob;
void main() {
  v_world = a_position;
  v_blob = a_blob;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
