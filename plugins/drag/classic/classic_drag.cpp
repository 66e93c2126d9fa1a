// plugins/drag/classic/classic_drag.cpp - the "classic_drag" plugin library: the drag laws of the
// paper (Gidaspow's Ergun / Wen-Yu switch) and its continuous blend.
#include "drag/classic/gidaspow.hpp"
#include "drag/classic/gidaspow_blend.hpp"

HSDPM_PLUGIN("classic_drag", "1.0.0", hsdpm::drag_classic::Gidaspow,
             hsdpm::drag_classic::GidaspowBlend)
