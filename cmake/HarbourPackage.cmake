# The Debian package (docs/deploy.md): `cpack -G DEB` in a build tree (scripts/package.sh) makes
# harbour_<HARBOUR_VERSION>_amd64.deb of what `cmake --install` puts under /usr. Its shared-library
# dependencies come from dpkg-shlibdeps (Cyclone DDS, spdlog, fmt, SQLite, GeographicLib, gpsd's
# libgps, …); the rest is what the programs run: python3 with matplotlib for `harbour demo`'s
# report.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME harbour)
set(CPACK_PACKAGE_VERSION ${HARBOUR_VERSION})
set(CPACK_PACKAGE_VENDOR "harbour")
set(CPACK_PACKAGE_CONTACT "harbour developers <harbour@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "DDS co-simulation of a docking planing boat: plant, pilot, ANN controller, GNSS feed, dashboard")
set(CPACK_PACKAGE_DESCRIPTION
    "harbour runs a planing boat's plant simulator, wave provider, logger, pilot, ANN trainer and\n controller, GPS/IMU bridge and web dashboard as separate processes exchanging IDL-typed\n ship state and commands over Eclipse Cyclone DDS.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-matplotlib, openssl")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gpsd, chromium")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://localhost/harbour")
include(CPack)
