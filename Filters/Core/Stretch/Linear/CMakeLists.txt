target_sources(FoldRemovalCore PRIVATE
  BlockSymmetricMatrix.cpp
  GalerkinProduct.cpp
  MeshCoarsening.cpp
  SparseCholesky.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
