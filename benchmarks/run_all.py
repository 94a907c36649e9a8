"""Run every benchmark (``make bench``): each prints ratios against a baseline run in the same process."""
import bench_mechanics
import bench_poincare
import bench_peers

if __name__ == "__main__":
    bench_mechanics.main()
    print()
    bench_poincare.main()
    bench_peers.main()
