occ_test(scenes_loader_test SOURCES loader_test.cc LIBS occ_scenes)
