from sb3_pgx.kfold.kfold import KFoldNPG, KFoldPPO, KFoldTRPO

__all__ = ["KFoldNPG", "KFoldPPO", "KFoldTRPO"]
