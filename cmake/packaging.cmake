# `seabed` as a Debian package (docs/install.md): `cpack -G DEB` in the build
# folder writes seabed_<version>_<arch>.deb with
#   /usr/bin/seabed                          the command line
#   /usr/share/seabed/assets/...             robots, scenarios, sweeps, safety data
#   /usr/share/seabed/scenarios              a link to assets/scenarios
#   /usr/share/seabed/web/viewer, web/node_modules/{three,urdf-loader,lil-gui,uplot}
#                                            the viewer and its vendored npm files
#   /usr/lib/python3/dist-packages/seabed    the Python module (when built)
# The installed programs find that folder through description/resources.h.
include(GNUInstallDirs)
install(TARGETS seabed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/seabed/assets)
install(CODE "file(CREATE_LINK assets/scenarios \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/seabed/scenarios SYMBOLIC)")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/viewer DESTINATION ${CMAKE_INSTALL_DATADIR}/seabed/web)
set(seabed_vendor ${PROJECT_SOURCE_DIR}/web/node_modules)
set(seabed_vendor_to ${CMAKE_INSTALL_DATADIR}/seabed/web/node_modules)
install(DIRECTORY ${seabed_vendor}/three/build DESTINATION ${seabed_vendor_to}/three)
install(DIRECTORY ${seabed_vendor}/three/examples/jsm DESTINATION ${seabed_vendor_to}/three/examples)
install(DIRECTORY ${seabed_vendor}/urdf-loader/src DESTINATION ${seabed_vendor_to}/urdf-loader)
install(DIRECTORY ${seabed_vendor}/lil-gui/dist DESTINATION ${seabed_vendor_to}/lil-gui)
install(DIRECTORY ${seabed_vendor}/uplot/dist DESTINATION ${seabed_vendor_to}/uplot)
foreach(package three urdf-loader lil-gui uplot)
  install(FILES ${seabed_vendor}/${package}/package.json ${seabed_vendor}/${package}/LICENSE
          DESTINATION ${seabed_vendor_to}/${package} OPTIONAL)
endforeach()
if(SEABED_PYTHON)
  # Debian's interpreter reads /usr/lib/python3/dist-packages.
  install(TARGETS seabed_python LIBRARY DESTINATION lib/python3/dist-packages/seabed)
  install(FILES ${PROJECT_SOURCE_DIR}/python/seabed/__init__.py ${PROJECT_SOURCE_DIR}/python/seabed/__init__.pyi
          DESTINATION lib/python3/dist-packages/seabed)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME seabed)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_CONTACT "seabed developers <seabed@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "series-elastic arm testbed: Bullet simulation, controllers, ISO/TS 15066 verdicts")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # seabed_<version>_<arch>.deb
set(CPACK_STRIP_FILES ON)              # the debug info stays in the build tree
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The shared libraries' packages from dpkg-shlibdeps (libbullet, liburdfdom,
# liborocos-kdl, libassimp, libcpp-httplib, ...), and the interpreter the
# module is for.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(SEABED_PYTHON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
endif()
include(CPack)
