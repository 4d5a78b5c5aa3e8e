// Replaced by the NMEA reader.
