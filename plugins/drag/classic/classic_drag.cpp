// plugins/drag/classic/classic_drag.cpp - the "classic_drag" plugin library: the drag laws of the
// paper (Gidaspow's Ergun / Wen-Yu switch) and its continuous blend, the two correlations alone,
// and the voidage function of Di Felice.
#include "drag/classic/di_felice.hpp"
#include "drag/classic/ergun.hpp"
#include "drag/classic/gidaspow.hpp"
#include "drag/classic/gidaspow_blend.hpp"
#include "drag/classic/wen_yu.hpp"

HSDPM_PLUGIN("classic_drag", "1.1.0", hsdpm::drag_classic::Gidaspow, hsdpm::drag_classic::GidaspowBlend,
             hsdpm::drag_classic::Ergun, hsdpm::drag_classic::WenYu, hsdpm::drag_classic::DiFelice)
