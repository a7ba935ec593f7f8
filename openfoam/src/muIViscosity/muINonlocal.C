/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

\*---------------------------------------------------------------------------*/

#include "muINonlocal.H"
#include "granularPhase.H"
#include "addToRunTimeSelectionTable.H"
#include "surfaceFields.H"
#include "fvm.H"
#include "fvc.H"
#include "midPoint.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{
    defineTypeNameAndDebug(muINonlocal, 0);

    addToRunTimeSelectionTable
    (
        viscosityModel,
        muINonlocal,
        dictionary
    );
}
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::viscosityModels::muINonlocal::readNonlocalCoeffs()
{
    A_ = muICoeffs_.get<scalar>("A");
    xiMin_ = dimensionedScalar
    (
        "xi_min", dimLength, muICoeffs_.getOrDefault<scalar>("xi_min", 1e-3)
    );
    alphaName_ = muICoeffs_.getOrDefault<word>("alpha", "alpha.granular");
    continuationStart_ = muICoeffs_.getOrDefault<scalar>("continuationStart", 0);
    continuationTime_ = muICoeffs_.getOrDefault<scalar>("continuationTime", 0);

    if (A_ < 0 || xiMin_.value() <= 0 || continuationTime_ < 0)
    {
        FatalIOErrorInFunction(muICoeffs_)
            << "muINonlocal needs A >= 0, xi_min > 0 and continuationTime"
            << " >= 0; got A " << A_ << ", xi_min " << xiMin_.value()
            << ", continuationTime " << continuationTime_
            << exit(FatalIOError);
    }
}


Foam::scalar Foam::viscosityModels::muINonlocal::amplitude() const
{
    if (continuationTime_ <= 0)
    {
        return A_;
    }
    const scalar t = U_.mesh().time().value();
    return A_*min(max((t - continuationStart_)/continuationTime_, 0), 1);
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::muINonlocal::inverseXiSquared
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
) const
{
    // k = dmu I/(I_0 A^2 d^2), written without dividing by p+, and capped
    // at 1/xi_min^2 where p+ -> 0
    const scalar dmu = law_.dmu();
    const dimensionedScalar Ad2(sqr(amplitude()*law_.d()));
    const dimensionedScalar kMax(1/sqr(xiMin_));
    const volScalarField shear(gammaDot*law_.d());
    return dmu*shear
       /max
        (
            law_.I0()*Ad2*sqrt(pPlus/law_.rhos()),
            dmu*shear/kMax
        );
}


void Foam::viscosityModels::muINonlocal::correctFluidity
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
)
{
    if (amplitude() == 0)
    {
        // Local: the boundary conditions have nothing to act on, and the
        // walls' faces keep their local viscosity too
        g_ == gammaDot/law_.mu(gammaDot, pPlus);
        return;
    }

    // The fluidity follows the velocity: the viscosity is corrected after
    // every MULES corrector as well, but g is solved again only once U has
    // changed (once per outer corrector)
    if (U_.eventNo() == fluidityEvent_)
    {
        return;
    }

    const volScalarField gRate(gammaDot/law_.mu(gammaDot, pPlus));

    const fvMesh& mesh = U_.mesh();
    const volScalarField& alpha =
        mesh.lookupObject<volScalarField>(alphaName_);

    const volScalarField granular(granularPhase::bulk(alpha));

    // A face carries fluidity only between two granular cells
    const surfaceScalarField granularFaces
    (
        pos(midPoint<scalar>(mesh).interpolate(granular) - granularPhase::bothBulk)
    );

    const dimensionedScalar kMax(1/sqr(xiMin_));
    const volScalarField k("fluidityK", inverseXiSquared(gammaDot, pPlus));

    // the air keeps its local viscosity, as in muI
    const volScalarField coeff(granular*k + (scalar(1) - granular)*kMax);

    fvScalarMatrix gEqn
    (
        fvm::Sp(coeff, g_)
      - fvm::laplacian(granularFaces, g_, "laplacian(fluidity)")
     ==
        coeff*gRate
    );

    gEqn.solve();
    fluidityEvent_ = U_.eventNo();

    if (debug && mesh.time().writeTime())
    {
        k.write();
    }
}


Foam::tmp<Foam::volScalarField> Foam::viscosityModels::muINonlocal::eta
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
)
{
    correctFluidity(gammaDot, pPlus);

    // p+/g wherever that is below eta_max, without dividing by g -> 0
    return pPlus/max(g_, pPlus/etaMax_ + dimensionedScalar("gSmall", g_.dimensions(), VSMALL));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::viscosityModels::muINonlocal::muINonlocal
(
    const word& name,
    const dictionary& viscosityProperties,
    const volVectorField& U,
    const surfaceScalarField& phi
)
:
    muI(name, viscosityProperties, U, phi, typeName + "Coeffs"),
    // readNonlocalCoeffs() sets their values, with the defaults
    A_(0),
    xiMin_("xi_min", dimLength, Zero),
    continuationStart_(0),
    continuationTime_(0),
    fluidityEvent_(-1),
    alphaName_(),
    g_
    (
        IOobject
        (
            "fluidity",
            U.time().timeName(),
            U.db(),
            IOobject::MUST_READ,
            IOobject::AUTO_WRITE
        ),
        U.mesh()
    )
{
    readNonlocalCoeffs();
    correct();
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

bool Foam::viscosityModels::muINonlocal::read
(
    const dictionary& viscosityProperties
)
{
    muI::read(viscosityProperties);
    readNonlocalCoeffs();
    fluidityEvent_ = -1;

    return true;
}


// ************************************************************************* //
