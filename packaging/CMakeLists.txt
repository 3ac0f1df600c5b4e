# Installation and the Debian package (CPack): the binary, its assets, the desktop entry and icon,
# the udev rule for the head controller, the manual page generated from the program's --help, and
# the README with docs/.
#   cmake --build build/release && (cd build/release && cpack -G DEB)
include(GNUInstallDirs)

install(DIRECTORY ${CMAKE_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/saccade/assets)
install(FILES desktop/saccade.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES desktop/saccade.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
# udev reads /usr/lib/udev/rules.d (and /lib/udev/rules.d, the same directory on Debian 12).
install(FILES udev/70-saccade.rules DESTINATION lib/udev/rules.d)
# The README with the pages it links to, so that its links hold in /usr/share/doc/saccade too.
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# Raster icons for menus that do not take SVG.
find_program(RSVG_CONVERT rsvg-convert)
if(RSVG_CONVERT)
  set(_icons "")
  foreach(size 48 128 256)
    set(_png ${CMAKE_CURRENT_BINARY_DIR}/icons/${size}/saccade.png)
    add_custom_command(OUTPUT ${_png}
                       COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/icons/${size}
                       COMMAND ${RSVG_CONVERT} -w ${size} -h ${size} ${CMAKE_CURRENT_SOURCE_DIR}/desktop/saccade.svg -o ${_png}
                       DEPENDS desktop/saccade.svg VERBATIM)
    install(FILES ${_png} DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps)
    list(APPEND _icons ${_png})
  endforeach()
  add_custom_target(saccade_icons ALL DEPENDS ${_icons})
else()
  message(STATUS "rsvg-convert not found: the package gets the SVG icon only")
endif()

# saccade(1), from `saccade --help` and every subcommand's --help.
set(_man ${CMAKE_CURRENT_BINARY_DIR}/saccade.1)
add_custom_command(OUTPUT ${_man}.gz
                   COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make-manpage.sh $<TARGET_FILE:saccade> ${_man} ${PROJECT_VERSION}
                   COMMAND gzip -n -9 -f ${_man}
                   DEPENDS saccade make-manpage.sh VERBATIM)
add_custom_target(saccade_manpage ALL DEPENDS ${_man}.gz)
install(FILES ${_man}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME saccade)
set(CPACK_PACKAGE_VENDOR "Saccade developers")
set(CPACK_PACKAGE_CONTACT "Saccade developers <saccade@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "teach a foveated stereo robot head new objects by moving them")
set(CPACK_PACKAGE_DESCRIPTION
    "A robot head with peripheral and foveal stereo cameras forms object hypotheses, looks at one, asks a\n"
    "teacher to move the object, keeps the features that moved with it and recognises the object later\n"
    "(Bevec and Ude's method). The teaching program (GLFW + Dear ImGui) runs on a simulated head that\n"
    "renders scanned household objects, or on real cameras and a Pololu Maestro head controller.")
string(REPLACE ";" "" CPACK_PACKAGE_DESCRIPTION "${CPACK_PACKAGE_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The shared libraries' packages, found by dpkg-shlibdeps from the binary itself.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# OpenGL needs a driver (Mesa's software one will do); a machine without a display needs Xvfb.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libgl1-mesa-dri, xvfb, xauth")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
