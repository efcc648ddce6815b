// PCL's VoxelGrid (2 cm) in the thread's CPU time, the peer of the `voxel_grid_2cm_cpu` bench:
// on a loaded machine wall time is mostly waiting for a core.
//
// Build (Debian's libpcl-dev, the flags of ../shared/bench-peers/run_pcl_plane.sh) and run on the
// cloud that script writes:
//   g++ -std=c++17 -O3 -DNDEBUG -march=native crates/sensorkit/benches/peers/pcl_voxel_cpu_time.cpp \
//       -o /tmp/bench-peers-build/pcl_voxel_cpu_time $(pkg-config --cflags --libs pcl_io pcl_filters pcl_common)
//   MALLOC_MMAP_THRESHOLD_=536870912 MALLOC_TRIM_THRESHOLD_=2147483648 \
//       /tmp/bench-peers-build/pcl_voxel_cpu_time /tmp/bench-peers-build/kinect_cloud.pcd 31
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

static double thread_cpu_ms()
{
	timespec t{};
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
	return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int main(int argc, char** argv)
{
	if (argc < 2) { std::fprintf(stderr, "usage: %s cloud.pcd [calls=31]\n", argv[0]); return 2; }
	const int calls = argc > 2 ? std::atoi(argv[2]) : 31;
	pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
	if (pcl::io::loadPCDFile(argv[1], *cloud) < 0) return 1;
	pcl::PointCloud<pcl::PointXYZ> out;
	auto run = [&] {
		pcl::VoxelGrid<pcl::PointXYZ> grid;
		grid.setInputCloud(cloud);
		grid.setLeafSize(0.02f, 0.02f, 0.02f);
		grid.filter(out);
	};
	run();  // warm-up
	std::vector<double> cpu, wall;
	for (int i = 0; i < calls; i++)
	{
		const double c0 = thread_cpu_ms();
		const auto w0 = std::chrono::steady_clock::now();
		run();
		wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
		cpu.push_back(thread_cpu_ms() - c0);
	}
	std::sort(cpu.begin(), cpu.end());
	std::sort(wall.begin(), wall.end());
	std::printf("PCL VoxelGrid 2 cm, %zu points -> %zu cells, %d calls: CPU median %.3f ms (min %.3f), wall median %.3f ms\n",
	            cloud->size(), out.size(), calls, cpu[calls / 2], cpu.front(), wall[calls / 2]);
	return 0;
}
