<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="ColonCTPhantom" class="vtkColonCTPhantomSource" label="Colon CT Phantom">
      <Documentation
        short_help="Synthetic CT colonography volume (HU) of a curved colon segment with folds and polyps, its true centerline and feature table."
        long_help="A CT volume in Hounsfield units of an insufflated colon segment (-1000 HU) in soft tissue (+40 HU) with haustral folds, sessile polyps, partial-volume blur and noise, plus the ground truth: the true centerline and the features' nominal geometry. Lengths in mm.">
        The colon runs along a smooth 3-D path through a body of soft tissue (an elliptic
        cylinder, with air outside it in the volume's corners) and leaves the volume through
        two faces (open ends). Around the true centerline c(s) (s = arc length, 0 where it
        enters the volume) the wall has radius R(s, phi) = R0 - sum of folds: each fold is a
        ridge of height h over a width w along s (a raised cosine, smooth where it meets the
        wall, or a half-sine: see Fold Profile), a full ring or a partial arc of a third of
        the circumference (tapered to zero at its ends); phi is measured from the centerline
        frame's Normal towards its Binormal. Polyps are balls of radius r centred
        on the wall: on the wall between folds, on a fold's crest and on a fold's side.
        The image is HU = tissue + (air - tissue) Phi(-d / blur) + Gaussian noise, d the
        signed distance to the wall (tissue positive), Phi the normal CDF: the value
        (air + tissue) / 2 lies exactly on the analytic wall. The same seed gives the
        identical volume. Realistic sizes: colon lumen radius 10-25 mm, folds 3-6 mm high,
        polyps of interest 6-10 mm across.
        Output 0 (Volume): vtkImageData with point scalars HU (float) and the labels
        FeatureId (0 wall, 1..nf folds, then one per polyp) and FeatureType (0 wall, 1 fold,
        2 polyp), set for voxels within Label Band of the wall on either side (polyps: within
        their radius plus one voxel of the centre). A surface extracted from the volume gets
        the labels by probing the nearest voxel (not by interpolation, which would mix ids).
        Output 1 (True Centerline): one polyline from face to face, sampled every Centerline
        Step mm, with ArcLength (mm), Radius (mm, distance to the nearest wall point, polyps
        included) and the rotation-minimizing frame Tangent, Normal, Binormal.
        Output 2 (Features): one row per FeatureId (row 0 the wall): FeatureId, FeatureType,
        Placement (polyps: 0 wall, 1 fold crest, 2 fold side; -1 otherwise), HostFeatureId
        (the fold a polyp sits on, 0 the wall), ArcLength_mm, Angle_rad, Width_mm (fold
        width; polyp diameter), Height_mm (fold height; polyp radius), AngularExtent (fraction
        of the circumference), Radius_mm (polyp radius), CenterX/Y/Z_mm (polyp centre; a
        fold's crest point at its angular centre) and Description.
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): each process makes
        only its part of the volume (the sub-extent ParaView asks for, a slab of z-slices),
        every voxel with the serial volume's value, noise included; the True Centerline and
        the Features table are on the first process only.
      </Documentation>
      <OutputPort name="Volume" index="0" />
      <OutputPort name="True Centerline" index="1" />
      <OutputPort name="Features" index="2" />

      <IntVectorProperty name="Preset" command="SetPreset" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Test (small)" />
          <Entry value="1" text="Benchmark 512x512x400" />
          <Entry value="2" text="Sharp bend" />
          <Entry value="3" text="Custom" />
          <Entry value="4" text="Partial folds" />
          <Entry value="5" text="Realistic" />
          <Entry value="6" text="Realistic benchmark" />
          <Entry value="7" text="Whole colon" />
        </EnumerationDomain>
        <Documentation>
          "Test (small)" (default): 80 x 80 x 100 voxels of 0.8 x 0.8 x 1.0 mm, S-curve,
          lumen radius 11 mm, 4 folds of 4 mm x 8 mm (the 2nd a partial fold of 1/3 of the
          circumference), 3 polyps of 8 mm diameter (wall, fold crest, fold side); well
          under a second.
          "Benchmark 512x512x400": 512 x 512 x 400 voxels of 0.7 x 0.7 x 1.0 mm (a full
          abdominal CT), lumen radius 12 mm, 16 folds, 12 polyps; a few seconds and about
          1.3 GB. "Sharp bend": 128 x 64 x 112 voxels of 0.8 x 0.8 x 1.0 mm, the colon comes
          in along z and turns by 90 degrees with a bend radius of 22 mm (twice the lumen
          radius) to leave along x. "Partial folds": the Test volume (80 x 80 x 100 voxels,
          S-curve, lumen radius 11 mm, 4 folds of 4 mm x 8 mm) with the 2nd, 3rd and 4th fold
          partial (1/3 of the circumference each, at 0, -90 and -150 degrees) and the 1st a
          full ring, as most haustral folds are partial: polyps of 8 mm diameter on the wall
          (between the 1st and 2nd fold, at -90 degrees), on the 3rd fold's crest and on the
          4th fold's side (a quarter of its width from the crest), both partial. The angles
          keep the partial folds and the polyps clear of Colon Flatten's cut at its default
          Cut Angle (0), which lies at about 100 degrees of the phantom's angle here. "Custom": the geometry and
          feature properties below (its number, 3, comes before "Partial folds" so that saved
          states keep their presets). "Realistic": the Test geometry 80 x 80 x 120 voxels long
          with what a real CT colonography scan has: tagged fluid (700 HU) pooled below a
          horizontal air-fluid level (gravity along +y, the patient's posterior axis; half a
          lumen radius deep at the lowest point), a collapsed segment between the 3rd and 4th
          fold that splits the lumen's air into two components, a small-bowel loop of air
          (radius 6 mm) 4 mm outside the colon wall, and a rectal catheter (a plastic tube of
          +60 HU, radii 2.25 and 3.5 mm, air inside, open at its tip) from the entry face to
          25 mm along the colon. The wall stays analytic under the fluid; the fluid level, the
          collapse, the small bowel and the catheter are in the field data of the volume and
          of the Features table. "Realistic benchmark": the Benchmark volume and features with
          the same four. "Whole colon": about 1.5 m of colon in 512 x 512 x 600 voxels of
          0.7 x 0.7 x 1.0 mm, along the colon's course: the rectum in through the lower z face,
          the sigmoid loop, the descending colon up the +x side, the splenic flexure, the
          transverse colon sagging anteriorly (-y), the hepatic flexure, the ascending colon
          down the -x side and the caecum out through the lower z face; the flexures are sharp
          bends (radius 32 mm). The lumen radius varies along the colon: rectum 16 mm, sigmoid
          12 mm, descending 13 mm, transverse 15 mm, ascending 18 mm, caecum 22 mm. 66 folds
          of 4 mm x 8 mm, two in three partial (1/3 of the circumference), and 13 polyps of 8 mm
          diameter on the wall, on crests and on sides. About 157 million voxels: about 17 s
          of CPU (on two threads) and 2.2 GB.
          Noise, blur, seed, HU values and label band apply to every preset.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="FoldProfile" label="Fold Profile" command="SetFoldProfile"
        number_of_elements="1" default_values="1" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Raised cosine" />
          <Entry value="1" text="Half-sine" />
        </EnumerationDomain>
        <Documentation>
          Every preset: the shape of the folds across their width w (height h, crest at the
          middle of the width, s0 the fold's base, s the arc length in mm). "Raised cosine":
          h (1 - cos(2 pi (s - s0) / w)) / 2, which leaves the wall with zero slope
          as real haustral folds do; h / 2 high at a quarter of the width. "Half-sine" (default, the paper's fold shape):
          h sin(pi (s - s0) / w), which meets the wall at an angle (slope pi h / w), like the
          Fold Phantom's folds; h / sqrt(2) high at a quarter of the width. The voxel grid
          rounds off what is sharper than a voxel: the half-sine's kinks at the base, the
          raised cosine's crest (twice as curved as the half-sine's) and the creases around
          polyps. On the noise-free Test preset, Colon Lumen Surface (defaults) lies within
          0.26 mm of the analytic wall with raised-cosine folds (worst at the crease of the
          polyp on a crest) and 0.24 mm with half-sine folds (at their bases), 0.033 mm on
          average. The folds' rows of the feature table are the same for both; the polyp on
          a fold's side sits lower on the raised cosine's flank.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="Dimensions" command="SetDimensions" number_of_elements="3"
        default_values="80 80 100">
        <IntRangeDomain name="range" min="8 8 8" max="2048 2048 2048" />
        <Documentation>
          Custom preset: number of voxels along x, y and z (default 80 80 100). At least 8 per
          axis and at most 1e9 voxels in all (about 12 bytes each).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="Spacing" command="SetSpacing" number_of_elements="3"
        default_values="0.8 0.8 1.0">
        <DoubleRangeDomain name="range" min="0.05 0.05 0.05" max="5 5 5" />
        <Documentation>
          Custom preset: voxel spacing in mm along x, y and z (default 0.8 0.8 1.0;
          anisotropic spacing is normal for CT). It must not be coarser than the smallest
          feature (a fold's height or half its width, a polyp's radius).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Origin" command="SetOrigin" number_of_elements="3"
        default_values="0 0 0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Custom preset: position of the centre of voxel (0, 0, 0) in mm (default 0 0 0).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="PathShape" label="Path Shape" command="SetPathShape"
        number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Straight" />
          <Entry value="1" text="S-curve" />
          <Entry value="2" text="Sharp bend" />
          <Entry value="3" text="Whole colon" />
        </EnumerationDomain>
        <Documentation>
          Custom preset: the path of the centerline. "Straight": along z through the volume's
          centre. "S-curve" (default): along z, swinging 0.12 of the x extent to each side and
          0.08 of the y extent (a non-planar curve). "Sharp bend": in along z, a quarter circle
          of radius twice the lumen radius in the x-z plane, out along x (needs a lumen radius
          of about 7 mm or more so that the label band fits inside the bend). "Whole colon": the
          Whole colon preset's course scaled to the volume (in and out through the lower z
          face; its bends of 32 mm radius at 512 x 512 x 600 voxels of 0.7 x 0.7 x 1.0 mm
          scale with the volume and must stay wider than the lumen radius plus about 6 mm),
          with the lumen radius constant.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="LumenRadius" label="Lumen Radius" command="SetLumenRadius"
        number_of_elements="1" default_values="11">
        <DoubleRangeDomain name="range" min="2" max="40" />
        <Documentation>
          Custom preset: radius R0 of the lumen between folds, in mm (default 11; an
          insufflated colon has 10-25 mm). The lumen plus 3 mm of wall must fit inside the
          body and the volume.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="NumberOfFolds" label="Number Of Folds" command="SetNumberOfFolds"
        number_of_elements="1" default_values="4">
        <IntRangeDomain name="range" min="0" max="40" />
        <Documentation>
          Custom preset: number of haustral folds, spaced evenly along the colon inside the
          volume (default 4). Polyps go in groups of four folds: one on the wall between the
          1st and 2nd fold, one on the 3rd fold's crest, one on the 4th fold's side.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="FoldHeight" label="Fold Height" command="SetFoldHeight"
        number_of_elements="1" default_values="4">
        <DoubleRangeDomain name="range" min="0.5" max="10" />
        <Documentation>
          Custom preset: how far a fold's crest reaches into the lumen, in mm (default 4;
          haustral folds are 3-6 mm high). Must be below the lumen radius.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FoldWidth" label="Fold Width" command="SetFoldWidth"
        number_of_elements="1" default_values="8">
        <DoubleRangeDomain name="range" min="1" max="30" />
        <Documentation>
          Custom preset: extent of a fold along the centerline, in mm (default 8): the
          ridge rises from the wall and returns to it over this length (its crest, Fold
          Height high, is at the middle).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="PartialFolds" label="Partial Folds" command="SetPartialFolds"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Custom preset: when on (default), every third fold (the 2nd, 5th, ...) spans a third
          of the circumference, as real haustral folds do, at angles 0, 120 and 240 degrees in
          turn; when off, every fold is a full ring.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="PolypRadius" label="Polyp Radius" command="SetPolypRadius"
        number_of_elements="1" default_values="4">
        <DoubleRangeDomain name="range" min="0" max="10" />
        <Documentation>
          Custom preset: radius of every polyp in mm (default 4, an 8 mm polyp; 0 for none).
          Must be positive (or 0), below half the lumen radius and leave room on the wall
          between folds.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Preset" value="3" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="NoiseSigma" label="Noise Sigma" command="SetNoiseSigma"
        number_of_elements="1" default_values="25">
        <DoubleRangeDomain name="range" min="0" max="200" />
        <Documentation>
          Standard deviation of the additive Gaussian CT noise in HU (default 25; low-dose CT
          colonography has about 20-50 HU; 0 for none).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="RandomSeed" label="Random Seed" command="SetRandomSeed"
        number_of_elements="1" default_values="1">
        <IntRangeDomain name="range" min="0" max="1000000" />
        <Documentation>
          Seed of the noise generator (default 1). The same seed gives the identical volume;
          another seed gives independent noise (the labels do not change).
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="BlurSigma" label="Blur Sigma" command="SetBlurSigma"
        number_of_elements="1" default_values="0.6">
        <DoubleRangeDomain name="range" min="0" max="3" />
        <Documentation>
          Partial-volume blur: standard deviation in mm of the Gaussian edge profile across
          the wall (default 0.6, about a CT scanner's resolution; 0 gives a sharp edge; at
          most a quarter of the lumen radius).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LumenAirHU" label="Lumen Air HU" command="SetLumenAirHU"
        number_of_elements="1" default_values="-1000" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-1100" max="0" />
        <Documentation>HU of the insufflated lumen (default -1000).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TissueHU" label="Tissue HU" command="SetTissueHU"
        number_of_elements="1" default_values="40" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-200" max="300" />
        <Documentation>HU of the colon wall and the surrounding soft tissue (default 40).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="OutsideAirHU" label="Outside Air HU" command="SetOutsideAirHU"
        number_of_elements="1" default_values="-1000" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-1100" max="0" />
        <Documentation>HU of the air outside the body, in the volume's corners (default -1000).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LabelBand" label="Label Band" command="SetLabelBand"
        number_of_elements="1" default_values="3" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.5" max="10" />
        <Documentation>
          How far from the wall, on either side, voxels carry fold labels, in mm (default 3;
          below the lumen radius). Wide enough for any surface extracted near the wall.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CenterlineStep" label="Centerline Step" command="SetCenterlineStep"
        number_of_elements="1" default_values="0.5" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.05" max="10" />
        <Documentation>Spacing of the true centerline's samples along its arc length, in mm (default 0.5).</Documentation>
      </DoubleVectorProperty>

      <PropertyGroup label="Phantom">
        <Property name="Preset" />
        <Property name="FoldProfile" />
      </PropertyGroup>
      <PropertyGroup label="Geometry (Custom preset)">
        <Property name="Dimensions" />
        <Property name="Spacing" />
        <Property name="Origin" />
        <Property name="PathShape" />
        <Property name="LumenRadius" />
      </PropertyGroup>
      <PropertyGroup label="Folds and Polyps (Custom preset)">
        <Property name="NumberOfFolds" />
        <Property name="FoldHeight" />
        <Property name="FoldWidth" />
        <Property name="PartialFolds" />
        <Property name="PolypRadius" />
      </PropertyGroup>
      <PropertyGroup label="CT Image">
        <Property name="NoiseSigma" />
        <Property name="RandomSeed" />
        <Property name="BlurSigma" />
        <Property name="LumenAirHU" />
        <Property name="TissueHU" />
        <Property name="OutsideAirHU" />
      </PropertyGroup>
      <PropertyGroup label="Ground Truth">
        <Property name="LabelBand" />
        <Property name="CenterlineStep" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
