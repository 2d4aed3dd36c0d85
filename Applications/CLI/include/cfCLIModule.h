#ifndef cfCLIModule_h
#define cfCLIModule_h

/** \file cfCLIModule.h
 * \brief The one header a CranioFace CLI includes: ModuleDescription (the declaration), Context (what the
 * body sees) and Run(). See Applications/CLI/README.md.
 *
 *   #include "cfCLIModule.h"
 *   int main(int argc, char * argv[])
 *   {
 *     cf::cli::ModuleDescription m("MeshCopy");
 *     m.Title("Mesh Copy").Category("CranioFace").Description("Copies a mesh").Version("0.1.0");
 *     m.Group("Input/Output");
 *     m.AddGeometry("inputMesh", "Input mesh").Index(0);
 *     m.AddGeometry("outputMesh", "Output mesh").Index(1).Output();
 *     m.AddReturnInteger("vertexCount", "Number of vertices");
 *     return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
 *       auto mesh = ReadMesh(ctx.GetString("inputMesh"));
 *       WriteMesh(*mesh, ctx.OutputPath("outputMesh"));   // a temporary, renamed on success
 *       ctx.SetReturn("vertexCount", mesh->GetNumberOfPoints());
 *       return 0;
 *     });
 *   }
 * \ingroup CranioFaceCLI
 */
#include "cfCLIContext.h"
#include "cfCLIModuleDescription.h"
#include "cfCLIParameterDescription.h"
#include "cfCLIRun.h"

#endif
