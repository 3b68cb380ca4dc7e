// GDAL opened when a height map first needs it, not when raycast starts.
//
// Linking libgdal makes every raycast process load it and the ~110 shared
// libraries it needs (HDF5, Poppler, PROJ, codecs, ...): `raycast --version`
// took 180 M instructions, most of them the dynamic linker resolving their
// symbols, and 37 MB of resident memory (issue 24, docs/benchmarks.md). So
// the terrain loader calls GDAL through this table, filled by dlopen and
// dlsym on first use. Included after GDAL's headers (for the types), it
// renames the functions loaders.cpp calls to the table's entries; the code
// calling them is unchanged.
#pragma once

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_srs_api.h>

// X(name): every GDAL function the loader calls (and CPLQuietErrorHandler,
// whose address it passes).
#define RAYCAST_GDAL_FUNCTIONS(X)                                                                            \
  X(CPLErrorReset)                                                                                           \
  X(CPLGetLastErrorMsg)                                                                                      \
  X(CPLPopErrorHandler)                                                                                      \
  X(CPLPushErrorHandler)                                                                                     \
  X(CPLQuietErrorHandler)                                                                                    \
  X(GDALAllRegister)                                                                                         \
  X(GDALClose)                                                                                               \
  X(GDALDataTypeIsComplex)                                                                                   \
  X(GDALGetDatasetDriver)                                                                                    \
  X(GDALGetDriverShortName)                                                                                  \
  X(GDALGetGeoTransform)                                                                                     \
  X(GDALGetRasterBand)                                                                                       \
  X(GDALGetRasterColorInterpretation)                                                                        \
  X(GDALGetRasterCount)                                                                                      \
  X(GDALGetRasterDataType)                                                                                   \
  X(GDALGetRasterNoDataValue)                                                                                \
  X(GDALGetRasterOffset)                                                                                     \
  X(GDALGetRasterScale)                                                                                      \
  X(GDALGetRasterUnitType)                                                                                   \
  X(GDALGetRasterXSize)                                                                                      \
  X(GDALGetRasterYSize)                                                                                      \
  X(GDALGetSpatialRef)                                                                                       \
  X(GDALOpenEx)                                                                                              \
  X(GDALRasterIO)                                                                                            \
  X(OSRGetAngularUnits)                                                                                      \
  X(OSRGetLinearUnits)                                                                                       \
  X(OSRIsGeographic)

namespace raycast::terrain::gdal_lazy {

struct Api {
// NOLINTNEXTLINE(bugprone-macro-parentheses): `name` is a declarator, not an expression
#define RAYCAST_GDAL_MEMBER(name) decltype(&::name) name = nullptr;
  RAYCAST_GDAL_FUNCTIONS(RAYCAST_GDAL_MEMBER)
#undef RAYCAST_GDAL_MEMBER
};

/// The table, GDAL opened on the first call (thread-safe). Throws
/// raycast::Error naming the library when it cannot be opened or lacks a
/// function.
const Api& api();

}  // namespace raycast::terrain::gdal_lazy

// From here on, a call GDALOpenEx(...) is the table's entry (not in
// gdal_lazy.cpp, which fills the table by these names).
#ifndef RAYCAST_GDAL_LAZY_TABLE
#define CPLErrorReset (::raycast::terrain::gdal_lazy::api().CPLErrorReset)
#define CPLGetLastErrorMsg (::raycast::terrain::gdal_lazy::api().CPLGetLastErrorMsg)
#define CPLPopErrorHandler (::raycast::terrain::gdal_lazy::api().CPLPopErrorHandler)
#define CPLPushErrorHandler (::raycast::terrain::gdal_lazy::api().CPLPushErrorHandler)
#define CPLQuietErrorHandler (::raycast::terrain::gdal_lazy::api().CPLQuietErrorHandler)
#define GDALAllRegister (::raycast::terrain::gdal_lazy::api().GDALAllRegister)
#define GDALClose (::raycast::terrain::gdal_lazy::api().GDALClose)
#define GDALDataTypeIsComplex (::raycast::terrain::gdal_lazy::api().GDALDataTypeIsComplex)
#define GDALGetDatasetDriver (::raycast::terrain::gdal_lazy::api().GDALGetDatasetDriver)
#define GDALGetDriverShortName (::raycast::terrain::gdal_lazy::api().GDALGetDriverShortName)
#define GDALGetGeoTransform (::raycast::terrain::gdal_lazy::api().GDALGetGeoTransform)
#define GDALGetRasterBand (::raycast::terrain::gdal_lazy::api().GDALGetRasterBand)
#define GDALGetRasterColorInterpretation (::raycast::terrain::gdal_lazy::api().GDALGetRasterColorInterpretation)
#define GDALGetRasterCount (::raycast::terrain::gdal_lazy::api().GDALGetRasterCount)
#define GDALGetRasterDataType (::raycast::terrain::gdal_lazy::api().GDALGetRasterDataType)
#define GDALGetRasterNoDataValue (::raycast::terrain::gdal_lazy::api().GDALGetRasterNoDataValue)
#define GDALGetRasterOffset (::raycast::terrain::gdal_lazy::api().GDALGetRasterOffset)
#define GDALGetRasterScale (::raycast::terrain::gdal_lazy::api().GDALGetRasterScale)
#define GDALGetRasterUnitType (::raycast::terrain::gdal_lazy::api().GDALGetRasterUnitType)
#define GDALGetRasterXSize (::raycast::terrain::gdal_lazy::api().GDALGetRasterXSize)
#define GDALGetRasterYSize (::raycast::terrain::gdal_lazy::api().GDALGetRasterYSize)
#define GDALGetSpatialRef (::raycast::terrain::gdal_lazy::api().GDALGetSpatialRef)
#define GDALOpenEx (::raycast::terrain::gdal_lazy::api().GDALOpenEx)
#define GDALRasterIO (::raycast::terrain::gdal_lazy::api().GDALRasterIO)
#define OSRGetAngularUnits (::raycast::terrain::gdal_lazy::api().OSRGetAngularUnits)
#define OSRGetLinearUnits (::raycast::terrain::gdal_lazy::api().OSRGetLinearUnits)
#define OSRIsGeographic (::raycast::terrain::gdal_lazy::api().OSRIsGeographic)
#endif  // RAYCAST_GDAL_LAZY_TABLE
