find_package(TBB REQUIRED)

occ_test(renderer_test
  SOURCES silhouette_test.cc occlusion_test.cc shading_test.cc
          determinism_test.cc render_test_util.cc tga_test.cc
  LIBS occ_renderer occ_geometry TBB::tbb OpenImageIO::OpenImageIO)
