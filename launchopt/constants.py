"""Named physical constants in SI, each with its source."""

from __future__ import annotations

#: Standard acceleration of gravity (CGPM 1901; ICAO Doc 7488/3). [m/s^2]
STANDARD_GRAVITY = 9.80665

#: Specific gas constant of dry air used by the ICAO Standard Atmosphere
#: (ICAO Doc 7488/3, R* / M0 = 8314.32 / 28.9644). The seed paper quotes
#: 287.05; the difference (1e-5 relative) moves Eq. (11) by under 1 mK. [J/(kg K)]
GAS_CONSTANT_AIR = 287.05287

#: Specific heat of air at constant pressure near 300-400 K (REFERENCE.md). [J/(kg K)]
SPECIFIC_HEAT_AIR = 1005.0

#: ISA sea-level temperature (ICAO Doc 7488/3). [K]
ISA_SEA_LEVEL_TEMPERATURE = 288.15

#: ISA sea-level pressure (ICAO Doc 7488/3). [Pa]
ISA_SEA_LEVEL_PRESSURE = 101325.0

#: ISA troposphere temperature lapse rate, 0-11 km geopotential (ICAO Doc 7488/3). [K/m]
ISA_LAPSE_RATE = 0.0065

#: Geopotential height of the ISA tropopause (ICAO Doc 7488/3). [m]
ISA_TROPOPAUSE_HEIGHT = 11000.0

#: Upper limit of the ISA layers modelled here (isothermal layer 11-20 km). [m]
ISA_MAX_HEIGHT = 20000.0

#: Offset between the Celsius and Kelvin scales (SI Brochure, 9th ed.). [K]
ZERO_CELSIUS = 273.15

#: International knot, 1852 m per hour (SI Brochure table 8). [m/s]
KNOT = 1852.0 / 3600.0

#: International foot (1959 agreement). [m]
FOOT = 0.3048
