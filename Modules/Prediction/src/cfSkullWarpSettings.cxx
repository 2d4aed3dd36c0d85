#include "cfSkullWarpSettings.h"

#include <ostream>

namespace cf
{
bool
operator==(const SkullWarpSettings & a, const SkullWarpSettings & b)
{
  return a.Enabled == b.Enabled && a.ControlPoints == b.ControlPoints && a.Smoothing == b.Smoothing;
}

bool
operator!=(const SkullWarpSettings & a, const SkullWarpSettings & b)
{
  return !(a == b);
}

std::ostream &
operator<<(std::ostream & os, const SkullWarpSettings & settings)
{
  return os << (settings.Enabled ? "on" : "off") << " (" << settings.ControlPoints << " control points, smoothing "
            << settings.Smoothing << ")";
}
} // namespace cf
