"""Running a course (issue #15): per-student variants of a problem
(:mod:`symdyn.course.variants`), rosters and assignments
(:mod:`symdyn.course.roster`), and class grading with the checker
(:mod:`symdyn.course.grade`, its rubric and report)."""
