# The Debian package: `cpack -G DEB` (or plain `cpack`) in a built build tree makes
# mndq_<version>_<arch>.deb holding what `cmake --install` installs, under /usr: the programs in
# /usr/bin, the Cyclone DDS configurations, the maps and plot.py in /usr/share/mndq, where the
# programs look (<their folder>/../share/mndq, common/util/data_files.h). Its Depends: the
# shared libraries' packages as dpkg-shlibdeps (dpkg-dev) finds them in the binaries
# (libddsc0debian, libprotobuf32, libabsl, libgflags, libgoogle-glog, libc6, libstdc++6, ...),
# and what is run rather than linked: python3 with matplotlib for plot.py (--plot), numpy for
# the Python module (/usr/lib/python3/dist-packages/mndq, python/CMakeLists.txt).
# tests/install/install_test.sh builds it and checks both.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME mndq)
set(CPACK_PACKAGE_VERSION 0.1.0)
set(CPACK_PACKAGE_CONTACT "MNDQ maintainers <maintainers@users.noreply.mndq.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "MNDQ: Nash-equilibrium Dyna-Q for search and rescue, distributed over Cyclone DDS")
# The extended description (dpkg-deb -I); the synopsis line above comes first.
string(CONCAT CPACK_DEBIAN_PACKAGE_DESCRIPTION
  "A robot in a grid world collects targets and reaches the exit while a patrolman chases it. "
  "MNDQ (Chen et al., FITEE 2024) combines layered Q-tables, a risk table, Dyna-Q planning and "
  "a 2x2 zero-sum game solved for its mixed Nash equilibrium. The package holds the trainer "
  "mndq_train, the paper's experiments (mndq_experiment), the distributed mndq_learner and "
  "mndq_actor over Cyclone DDS (loopback by default), mndq_monitor, mndq_eval and mndq_inject, "
  "with the bundled maps, the Cyclone DDS configurations and the plotting script in "
  "/usr/share/mndq.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # mndq_0.1.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # appended to the Depends below
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-matplotlib, python3-numpy")
set(CPACK_STRIP_FILES ON)
include(CPack)
