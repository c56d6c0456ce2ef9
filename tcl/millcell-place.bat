@echo off
rem millcell-place for Windows: runs millcell-place.tcl (beside this file, with millcell-post.tcl) with a
rem Tcl 8.6 tclsh: %MILLCELL_TCLSH% if set, else tclsh86 on the PATH. Arguments as for millcell-place.tcl.
setlocal
if "%MILLCELL_TCLSH%"=="" set MILLCELL_TCLSH=tclsh86
"%MILLCELL_TCLSH%" "%~dp0millcell-place.tcl" %*
exit /b %ERRORLEVEL%
