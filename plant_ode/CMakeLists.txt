# The ODE plant of the Panda, its URDF loader and the KDL rigid-body model.
add_compile_options(${MAIF_TIMED_OPT})  # -O3 in Release (also camera/): it runs in every loop step, camera_bench times it

# data/panda.urdf compiled in, so that an installed or copied `maif` needs no source tree; reconfigures
# when the file changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MAIF_DATA_DIR}/panda.urdf)
file(READ ${MAIF_DATA_DIR}/panda.urdf MAIF_SHIPPED_URDF)
string(FIND "${MAIF_SHIPPED_URDF}" ")maif_urdf\"" delimiter_at)
if(NOT delimiter_at EQUAL -1)
  message(FATAL_ERROR "data/panda.urdf contains the raw-string delimiter of shipped_urdf.cpp.in")
endif()
configure_file(src/shipped_urdf.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_urdf.cpp @ONLY)

add_library(maif_plant
  ${CMAKE_CURRENT_BINARY_DIR}/shipped_urdf.cpp
  src/arm_description.cpp
  src/rigid_body_model.cpp
  src/plant.cpp
  src/gaussian_noise.cpp)
maif_unity_build(maif_plant 8)  # one batch
target_include_directories(maif_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(maif_plant
  PUBLIC Eigen3::Eigen
  PRIVATE maif_warnings PkgConfig::ODE ${urdfdom_LIBRARIES} orocos-kdl)
target_include_directories(maif_plant PRIVATE ${urdfdom_INCLUDE_DIRS})

# The OSMesa camera (plant_ode/camera/).
add_subdirectory(camera)
