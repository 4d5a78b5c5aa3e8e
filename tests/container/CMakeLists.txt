# Container tier: the Debian package and the images under rootful podman (scripts/containers.sh
# sets it up, installing podman from Debian's archive when missing). Each test is skipped (CTest
# "Not Run", the reason printed) where containers cannot run. The image is made once from this
# build tree's package (nothing is compiled twice) and removed by the last test.
set(dir ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME container_deb_image COMMAND ${dir}/deb_image_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME container_compose_profiles COMMAND ${dir}/compose_profiles_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME container_compose_secured COMMAND ${dir}/compose_security_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME container_dockerfile_full COMMAND ${dir}/dockerfile_full_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME container_image_cleanup COMMAND ${dir}/image_cleanup.sh ${CMAKE_BINARY_DIR})
# Not serial: the image build is mostly downloading and unpacking Debian packages, which can
# overlap another test; the compose test comes after the package test, which makes the image.
set_tests_properties(container_deb_image container_compose_profiles container_compose_secured
  PROPERTIES
  LABELS "container;deploy" TIMEOUT 900 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED harbour_ci_image)
set_tests_properties(container_compose_profiles container_compose_secured PROPERTIES
  DEPENDS container_deb_image)
# The image takes minutes to make and the compose tests wait for it: start it early.
set_tests_properties(container_deb_image PROPERTIES COST 900)
set_tests_properties(container_compose_profiles PROPERTIES COST 800)
set_tests_properties(container_compose_secured PROPERTIES COST 700)
# The full multi-stage build compiles everything again: only with HARBOUR_CONTAINER_FULL=1.
set_tests_properties(container_dockerfile_full PROPERTIES
  LABELS "container;deploy" TIMEOUT 2400 SKIP_RETURN_CODE 77)
set_tests_properties(container_image_cleanup PROPERTIES
  LABELS "container;deploy" TIMEOUT 60 FIXTURES_CLEANUP harbour_ci_image)
