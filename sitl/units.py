"""The one place where JSBSim's imperial units meet our SI units."""

FT = 0.3048                 # m per ft
INCH = 0.0254               # m per in
SLUG = 14.59390294          # kg per slug
SLUG_FT2 = SLUG * FT * FT   # kg m^2 per slug ft^2


def ft_from_m(x: float) -> float:
    return x / FT


def m_from_in(x: float) -> float:
    return x * INCH
