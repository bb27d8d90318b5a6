# assimp is linked only as an independent reader of the PLY files we write;
# bzip2 to build compressed inputs (concatenated, corrupt) by hand.
vantage_add_test(io_tests
  SOURCES bal_io_test.cc ply_io_test.cc
  LIBS vantage_io assimp::assimp BZip2::BZip2)
