from sb3_pgx.cli import main

if __name__ == "__main__":
    main()
