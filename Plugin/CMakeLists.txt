paraview_add_plugin(FoldRemoval
  VERSION "${PROJECT_VERSION}"
  MODULES FoldRemoval::Filters
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../Filters/vtk.module"
  SERVER_MANAGER_XML
    ColonCenterline.xml
    ColonFlatten.xml
    ColonCTPhantom.xml
    ColonLumenSurface.xml
    FoldMetrics.xml
    FoldPhantom.xml
    MapToColon.xml
    NIfTIImageReader.xml
    QuasistaticStretch.xml
    SheetDistortion.xml
    WallIntensity.xml
    )
