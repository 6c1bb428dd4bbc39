/*
 * homogeneous_shader.h - the one "homogeneous" shader descriptor, shared by the
 * built-in registration in libdecoupled and by build/plugins/homogeneous.so.
 */
#ifndef DC_HOMOGENEOUS_SHADER_H
#define DC_HOMOGENEOUS_SHADER_H

#include "decoupled_shader.h"

extern const dc_shader_desc dc_homogeneous_shader;

#endif
