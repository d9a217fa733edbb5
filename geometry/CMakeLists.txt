# geometry/: conic and quadric algebra, projection, MVEE, IoU, offsets.
# CGAL's heavy headers stay inside convex_hull.cc.
add_library(occ_geometry
  ellipse.cc
  ellipsoid.cc
  projection.cc
  offsets.cc
  convex_hull.cc
  mvee.cc
  mvee2d.cc
  ellipse_iou.cc
  ellipsoid_iou.cc
)
target_include_directories(occ_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_geometry PUBLIC occ_util Eigen3::Eigen PRIVATE CGAL::CGAL)
