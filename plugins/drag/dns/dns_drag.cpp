// plugins/drag/dns/dns_drag.cpp - the "dns_drag" plugin library: drag laws fitted to fully resolved
// simulations of random sphere arrays (Koch-Hill, Beetstra/BVK with its polydisperse correction,
// Tenneti-Garg-Subramaniam, Tang et al.).
#include "drag/dns/beetstra.hpp"
#include "drag/dns/koch_hill.hpp"
#include "drag/dns/tang.hpp"
#include "drag/dns/tenneti.hpp"

HSDPM_PLUGIN("dns_drag", "1.0.0", hsdpm::drag_dns::KochHill, hsdpm::drag_dns::Beetstra,
             hsdpm::drag_dns::Tenneti, hsdpm::drag_dns::Tang)
