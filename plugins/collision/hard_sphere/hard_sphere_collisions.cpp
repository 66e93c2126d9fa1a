// plugins/collision/hard_sphere/hard_sphere_collisions.cpp - the "hard_sphere_collisions" plugin
// library: the Wang & Mason (e, mu), Walton (e, mu, beta0) and frictionless (e) collision models.
#include "collision/hard_sphere/frictionless.hpp"
#include "collision/hard_sphere/walton.hpp"
#include "collision/hard_sphere/wang_mason.hpp"

HSDPM_PLUGIN("hard_sphere_collisions", "1.0.0", hsdpm::collision_hard_sphere::WangMason,
             hsdpm::collision_hard_sphere::Walton, hsdpm::collision_hard_sphere::Frictionless)
