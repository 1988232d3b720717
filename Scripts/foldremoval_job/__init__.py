"""The FoldRemoval main job as a library (run in pvbatch): CT volume in, fold-free flattened
colon out. Scripts/main_job.py is its command line; Scripts/reproduce_paper.py and the tests in
Testing/Python build the same pipeline from these modules.

    options    the command line's options and their defaults (parse_args)
    messages   JobError, VTK's messages captured per stage, the progress line of each stage
    volumes    the input volume: the Colon CT Phantom, a DICOM series or a volume file, in HU
    dicom      a DICOM series folder read in patient coordinates (volumes runs it as a source)
    pipeline   the filter chain from the volume to the metrics (run)
    report     the result files, pictures and state file, and the summary
    progress   the stretch's load-step lines while it runs (its ProgressEvent observed)
    cohort     --cohort: every study of a folder or list, resumable, over MPI ranks
    paper      the paper's Fold Phantom experiments: its figures and the crest-line curvature
"""
