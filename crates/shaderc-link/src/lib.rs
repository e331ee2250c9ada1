//! Nothing but native libraries: see `build.rs`. shadelab's build script names this crate
//! (`use shadelab_shaderc_link as _;`) so that its link line gets them.
#![no_std]
