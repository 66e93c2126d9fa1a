// hsdpm/sdk/drag.hpp - SDK support for drag-law plugins (included by hsdpm/sdk/plugin.hpp).
//
// A drag law derives from hsdpm::sdk::DragLaw and implements
//     double f_d(const hsdpm::sdk::DragPoint& p) const;
// returning the dimensionless drag F_d of hsdpm/abi/hsdpm_drag.h for one particle. The SDK loops
// over the batch, derives k_p and beta from F_d and checks every result for NaN or Inf.
#pragma once

#include "hsdpm/abi/hsdpm_drag.h"

namespace hsdpm::sdk {

// Everything a drag law may use about one particle (SI units).
struct DragPoint {
  double d_p;      // particle diameter [m]
  double rho_g;    // gas density [kg m^-3]
  double mu_g;     // gas viscosity [Pa s]
  double eps;      // void fraction [-]
  double u_slip;   // interstitial slip speed |u - v| [m s^-1]
  double re;       // eps rho_g u_slip d_p / mu_g [-]
  double d_sauter; // local Sauter mean diameter [m] (d_p when the host gave none)
  double phi_s;    // local solids fraction [-] (1 - eps when the host gave none)
};

template <class T>
struct DragAdapter {
  static constexpr hsdpm_kind kind = HSDPM_KIND_DRAG;

  static hsdpm_status evaluate(const hsdpm_instance* self, const hsdpm_drag_batch* in,
                               hsdpm_drag_result* out, hsdpm_error* err) noexcept {
    return guarded(err, [&]() -> hsdpm_status {
      const T& law = self_of<T>(self);
      const hsdpm_drag_batch& b = checked(in, HSDPM_TYPE_DRAG_BATCH, "drag batch");
      hsdpm_drag_result& r = const_cast<hsdpm_drag_result&>(
          checked<hsdpm_drag_result>(out, HSDPM_TYPE_DRAG_RESULT, "drag result"));
      if (b.n > 0 && (b.d_p == nullptr || b.rho_g == nullptr || b.mu_g == nullptr ||
                      b.eps == nullptr || b.u_slip == nullptr))
        throw ArgumentError("drag batch: d_p, rho_g, mu_g, eps and u_slip are required");
      if ((T::needs & HSDPM_DRAG_NEEDS_D_SAUTER) && b.n > 0 && b.d_sauter == nullptr)
        throw ArgumentError("drag batch: this law needs d_sauter");
      for (size_t i = 0; i < b.n; ++i) {
        DragPoint p;
        p.d_p = b.d_p[i];
        p.rho_g = b.rho_g[i];
        p.mu_g = b.mu_g[i];
        p.eps = b.eps[i];
        p.u_slip = b.u_slip[i];
        p.re = p.eps * p.rho_g * p.u_slip * p.d_p / p.mu_g;
        p.d_sauter = b.d_sauter != nullptr ? b.d_sauter[i] : p.d_p;
        p.phi_s = b.phi_s != nullptr ? b.phi_s[i] : 1.0 - p.eps;
        const double f_d = law.f_d(p);
        if (!std::isfinite(f_d)) {
          write_error(err, ("drag law produced " + format_number(f_d) + " at eps = " +
                            format_number(p.eps) + ", Re = " + format_number(p.re))
                               .c_str());
          return HSDPM_E_NUMERICAL;
        }
        if (r.f_d != nullptr) r.f_d[i] = f_d;
        if (r.k_p != nullptr) r.k_p[i] = 3.0 * M_PI * p.mu_g * p.d_p * p.eps * f_d;
        if (r.beta != nullptr) r.beta[i] = 18.0 * p.mu_g * p.eps * (1.0 - p.eps) * f_d / (p.d_p * p.d_p);
      }
      return HSDPM_OK;
    });
  }

  static hsdpm_drag_ops make_ops() {
    hsdpm_drag_ops ops = {HSDPM_HEADER_INIT(hsdpm_drag_ops, HSDPM_TYPE_DRAG_OPS), T::needs, 0u,
                          &evaluate};
    return ops;
  }
};

struct DragLaw : ModelDefaults {
  static constexpr uint32_t needs = 0;  // HSDPM_DRAG_NEEDS_* bits
  template <class T>
  using Adapter = DragAdapter<T>;
};

}  // namespace hsdpm::sdk
