#include "cfTriangleMeshPointLocator.h"
#include "cfVTKMeshBridge.h"
#include <vtkSphereSource.h>
#include <gtest/gtest.h>
#include <chrono>
#include <random>
TEST(Speed, Locator){
  for (int res : {60, 160}) {
  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(40); sphere->SetThetaResolution(res); sphere->SetPhiResolution(res); sphere->Update();
  auto mesh = cf::PolyDataToTriangleMesh(sphere->GetOutput());
  auto loc = cf::TriangleMeshPointLocator::New();
  auto t0 = std::chrono::steady_clock::now();
  loc->Build(*mesh, true);
  auto t1 = std::chrono::steady_clock::now();
  std::mt19937 rng(1); std::normal_distribution<> g(0,1); std::uniform_real_distribution<> u(-0.1,0.1);
  cf::TriangleMesh::PointArrayType q(20000,3);
  for (int i=0;i<20000;++i){ Eigen::RowVector3d d(g(rng),g(rng),g(rng)); d.normalize(); q.row(i)=d*(40+u(rng)); }
  std::vector<cf::TriangleMeshPointLocator::Result> r;
  loc->SetNumberOfThreads(1);
  auto c0 = std::clock();
  auto t2 = std::chrono::steady_clock::now();
  loc->FindClosestPoints(q, r);
  auto t3 = std::chrono::steady_clock::now();
  auto c1 = std::clock();
  std::cout << mesh->GetNumberOfTriangles() << " tris build " << std::chrono::duration<double>(t1-t0).count() << " s, 20k queries " << std::chrono::duration<double>(t3-t2).count() << " s cpu " << double(c1-c0)/CLOCKS_PER_SEC << "\n";
  }
}
