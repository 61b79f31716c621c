// The project's OpenGL entry point (glad 2, generated at build time).
#pragma once
#include <glad/gl.h>
