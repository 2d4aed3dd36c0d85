# cmake -DPHANTOM=<HeadPhantom> -DOUTPUT=<folder> -P MakePipelineCohort.cmake
# The Pipeline tests' data, made once and kept (HeadPhantom resumes: complete subject folders are skipped):
#   OUTPUT/cohort/subject_00000..00002/ct.nrrd    HeadPhantom seed 1 at 1.5 mm, with ground truth and landmarks
#   OUTPUT/cohort/subject_00003/ct_dicom/         subject 3, as a DICOM series
# (1.5 mm: at 2 mm the surface stage does not separate the mandible of subjects 1 and 3.)
#   OUTPUT/cohort/broken.nrrd                     a truncated volume (header says 64^3 shorts, 100 bytes follow)
#   OUTPUT/heldout/subject_00004/                 a subject outside the cohort, for ReconstructFace
#   OUTPUT/slicer.txt, OUTPUT/slicer/             FitCraniofacialCohort.SlicerRun
file(MAKE_DIRECTORY ${OUTPUT}/cohort ${OUTPUT}/heldout)
foreach(_run "--count;3;--volumeFormat;nrrd;--outputDirectory;${OUTPUT}/cohort"
    "--index;3;--count;1;--volumeFormat;dicom;--outputDirectory;${OUTPUT}/cohort"
    "--index;4;--count;1;--volumeFormat;nrrd;--outputDirectory;${OUTPUT}/heldout")
  execute_process(COMMAND ${PHANTOM} --quiet --seed 1 --spacing 1.5 ${_run} RESULT_VARIABLE _rc ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "HeadPhantom ${_run} failed (${_rc}): ${_err}")
  endif()
endforeach()
file(WRITE ${OUTPUT}/cohort/broken.nrrd
  "NRRD0004\ntype: short\ndimension: 3\nspace: left-posterior-superior\nsizes: 64 64 64\n"
  "space directions: (2,0,0) (0,2,0) (0,0,2)\nspace origin: (0,0,0)\nendian: little\nencoding: raw\n\n"
  "0123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789")
# The Slicer invocation test's list and kept output folder.
file(MAKE_DIRECTORY ${OUTPUT}/slicer)
file(WRITE ${OUTPUT}/slicer.txt "# one subject, relative to this list\ncohort/subject_00000\n")
