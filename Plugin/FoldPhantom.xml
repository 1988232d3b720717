<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="FoldPhantom" class="vtkFoldPhantomSource" label="Fold Phantom">
      <Documentation
        short_help="Mathematical phantom of the colon wall: a sheet with half-sine folds and hemispherical polyps (mm)."
        long_help="The phantoms of the paper's section 3.1 as a triangulated sheet, x in [0, Sheet Length] (the stretch axis), y in [0, Sheet Width], z towards the lumen, all in mm.">
        A fold is the half-sine ridge z = h sin(pi (x - x0) / w) for x0 &lt;= x &lt;= x0 + w,
        across the whole sheet width or a fraction (Extent) of it, tapered to zero over one
        fold width at both ends with a raised cosine. A polyp is a sphere of radius r centred
        on the wall point above (cx, cy): a hemisphere on the flat wall, a little more than a
        hemisphere on a fold's crest, tilted on a fold's side. Every vertex lies on the
        analytic surface; the rim where a polyp meets the wall is a mesh line.
        Presets (realistic sizes): "Paper Fig. 2a" (default): 80 x 40 mm sheet, one fold
        (x0 = 40 mm, w = 20 mm, h = 5 mm, full width), an 8 mm polyp (r = 4 mm) on the flat
        wall at (20, 20) mm and one on the fold's crest at (50, 20) mm. "Paper Fig. 2d": the
        same, with the second polyp on the fold's side at (45, 20) mm (x0 + w/4).
        "Partial Fold": as Fig. 2d, but the fold spans only the middle third of the sheet
        width (Extent 1/3, y = 13.3 to 26.7 mm), as most haustral folds subtend about a third
        of the circumference; its raised-cosine ends meet on the centre line y = 20 mm (its
        only line at full height), where the side polyp sits, so the fold falls away under
        the polyp in y as well (to 0.35 of its height at the polyp's edges, y = 16 and 24).
        Typical haustral folds are 3-6 mm high; polyps of interest are 6-10 mm in diameter.
        Output 0 (Surface): the triangles, normals towards the lumen (+z), point arrays
        FeatureId (0 wall, 1..nf folds, then one per polyp), FeatureType (0 wall, 1 fold,
        2 polyp) and Normals. Output 1 (Features): a table with one row per FeatureId (row 0
        the wall): FeatureId, FeatureType, X_mm, Y_mm (fold: crest line x0 + w/2 and centre
        of its span; polyp: centre), Width_mm (fold w; polyp diameter), Extent (fraction of
        the sheet width), Height_mm (fold h; polyp r), Radius_mm (polyp r) and
        CrestCurvature_per_mm (fold h pi^2/w^2; polyp 1/r).
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): each process makes
        its piece of the sheet, a contiguous range of the triangles with the points they use
        (points on a boundary between pieces are in both) and their global ids (point array
        GlobalPointIds, the index in the whole sheet); the Features table is on the first
        process only.
      </Documentation>
      <OutputPort name="Surface" index="0" />
      <OutputPort name="Features" index="1" />

      <IntVectorProperty name="Preset" command="SetPreset" number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Custom" />
          <Entry value="1" text="Paper Fig. 2a" />
          <Entry value="2" text="Paper Fig. 2d" />
          <Entry value="3" text="Partial Fold" />
        </EnumerationDomain>
        <Documentation>
          Which folds and polyps to build. "Paper Fig. 2a": one fold, a polyp on the flat wall
          and one on the fold's crest. "Paper Fig. 2d": one fold, a polyp on the flat wall and
          one on the fold's side. "Partial Fold": Fig. 2d's fold over the middle third of the
          width (Extent 1/3), a polyp on the flat wall and one on the fold's side, on the
          fold's centre line. "Custom": the Folds and Polyps below. With another preset, Folds
          and Polyps are ignored (and hidden); Sheet Length, Sheet Width and Mesh Spacing
          apply to every preset (the presets' features are placed for the 80 x 40 mm sheet).
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="SheetLength" label="Sheet Length" command="SetSheetLength"
        number_of_elements="1" default_values="80">
        <DoubleRangeDomain name="range" min="1" max="500" />
        <Documentation>Length of the sheet in x, the stretch axis, in mm (default 80).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SheetWidth" label="Sheet Width" command="SetSheetWidth"
        number_of_elements="1" default_values="40">
        <DoubleRangeDomain name="range" min="1" max="500" />
        <Documentation>Width of the sheet in y, across the folds, in mm (default 40).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MeshSpacing" label="Mesh Spacing" command="SetMeshSpacing"
        number_of_elements="1" default_values="0.4">
        <DoubleRangeDomain name="range" min="0.05" max="5" />
        <Documentation>
          Target edge length of the triangles in mm (default 0.4, so an 8 mm polyp spans 20
          edges). It must be at most a quarter of every fold width and polyp diameter; the
          sheet may have at most 20 million vertices.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Folds" command="SetFold" use_index="1" repeat_command="1"
        number_of_elements_per_command="5" set_number_command="SetNumberOfFolds"
        default_values="40 20 5 1 -1">
        <Documentation>
          Folds of the Custom preset, five numbers each: position x0 (mm, where the ridge
          starts), width w (mm, its extent in x), height h (mm, of the crest; 3-6 mm is
          typical), extent (fraction of the sheet width spanned in y, in (0, 1]; real folds
          subtend about 1/3 of the circumference) and centre y of that span (mm; -1 for the
          sheet's centre). The fold must lie within the sheet: 0 &lt;= x0 and x0 + w &lt;=
          Sheet Length.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="0" />
          <ShowComponentLabels>
            <ComponentLabel component="0" label="x0 (mm)" />
            <ComponentLabel component="1" label="width (mm)" />
            <ComponentLabel component="2" label="height (mm)" />
            <ComponentLabel component="3" label="extent" />
            <ComponentLabel component="4" label="center y (mm)" />
          </ShowComponentLabels>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Polyps" command="SetPolyp" use_index="1" repeat_command="1"
        number_of_elements_per_command="3" set_number_command="SetNumberOfPolyps"
        default_values="20 20 4 50 20 4">
        <Documentation>
          Polyps of the Custom preset, three numbers each: centre x and y (mm) and radius r
          (mm; diameters of 6-10 mm are typical). The sphere of radius r is centred on the
          wall point above (x, y). A polyp and a margin of two mesh spacings around it must
          lie within the sheet, and polyps must not overlap.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="0" />
          <ShowComponentLabels>
            <ComponentLabel component="0" label="center x (mm)" />
            <ComponentLabel component="1" label="center y (mm)" />
            <ComponentLabel component="2" label="radius (mm)" />
          </ShowComponentLabels>
        </Hints>
      </DoubleVectorProperty>

      <PropertyGroup label="Sheet">
        <Property name="Preset" />
        <Property name="SheetLength" />
        <Property name="SheetWidth" />
        <Property name="MeshSpacing" />
      </PropertyGroup>
      <PropertyGroup label="Features (Custom preset)">
        <Property name="Folds" />
        <Property name="Polyps" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
